"""A controller of one's own, in Python: a PD attitude loop under a PD position loop and a PD
altitude loop, commanding thrust and roll and pitch torques, the inputs of the shipped drive
(FlightController in drive mode) in the flight-commands system.

Run in the master as a Python component (python/orchestrator/python_components.py):

    wriggle run flight-commands --swap controller=examples/pd_controller.py:PDController \\
        --set rigid_body.roll0=10deg --stop-time 2

or built into an FMU with pythonfmu (examples/pd_controller_fmu.py) for any FMI tool.

It reads the body's state (RigidBody's outputs, SI units; velocity in body axes, position in
world axes) and writes thrust_cmd (N), torque_cmd_x and torque_cmd_y (N m). The gains are
parameters; the attitude gains are the shipped controller's (Fuller 2014), the position and
altitude gains estimates."""
import math

STATE = ["roll", "pitch", "yaw", "omega_x", "omega_y", "omega_z", "pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z"]
UNITS = dict(zip(STATE, ["rad"] * 3 + ["rad/s"] * 3 + ["m"] * 3 + ["m/s"] * 3))
MASS, G = 81e-6, 9.81  # kg (Table I), m/s^2


class PDController:
    """PD attitude, position and altitude control commanding thrust and roll/pitch torques"""

    inputs = dict.fromkeys(STATE, 0.0)
    outputs = {"thrust_cmd": MASS * G, "torque_cmd_x": 0.0, "torque_cmd_y": 0.0}
    parameters = {
        "mass": MASS, "g": G,
        "kp_attitude": 4e-6, "kd_attitude": 2e-7,           # N m/rad, N m s/rad (Fuller 2014)
        "kp_position": 8.0, "kd_position": 1.2,             # rad/m, rad s/m (estimate)
        "attitude_limit": 0.3,                              # rad (estimate)
        "kp_altitude": MASS * (2 * math.pi * 2) ** 2,       # N/m: a 2 Hz altitude loop (estimate)
        "kd_altitude": 2 * MASS * (2 * math.pi * 2),        # N s/m
    }
    units = {**UNITS, "thrust_cmd": "N", "torque_cmd_x": "N.m", "torque_cmd_y": "N.m", "mass": "kg",
             "g": "m/s2", "kp_attitude": "N.m/rad", "kd_attitude": "N.m.s/rad", "kp_position": "rad/m",
             "kd_position": "rad.s/m", "attitude_limit": "rad", "kp_altitude": "N/m", "kd_altitude": "N.s/m"}

    def step(self, t, h):
        cr, sr, cp, sp = math.cos(self.roll), math.sin(self.roll), math.cos(self.pitch), math.sin(self.pitch)
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        # velocity to the heading frame and the vertical (R = Rz(yaw) Ry(pitch) Rx(roll) applied to body axes)
        vy1, vz1 = cr * self.vel_y - sr * self.vel_z, sr * self.vel_y + cr * self.vel_z
        vhx, vhy, vz = cp * self.vel_x + sp * vz1, vy1, -sp * self.vel_x + cp * vz1
        ehx, ehy = -(cy * self.pos_x + sy * self.pos_y), -(-sy * self.pos_x + cy * self.pos_y)
        lim = self.attitude_limit
        pitch_sp = max(-lim, min(lim, self.kp_position * ehx - self.kd_position * vhx))
        roll_sp = max(-lim, min(lim, -(self.kp_position * ehy - self.kd_position * vhy)))
        self.torque_cmd_x = -(self.kp_attitude * (self.roll - roll_sp) + self.kd_attitude * self.omega_x)
        self.torque_cmd_y = -(self.kp_attitude * (self.pitch - pitch_sp) + self.kd_attitude * self.omega_y)
        thrust = self.mass * self.g - self.kp_altitude * self.pos_z - self.kd_altitude * vz
        self.thrust_cmd = max(0.0, thrust / max(0.2, cr * cp))
