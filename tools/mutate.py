"""Mutation testing with a curated, versioned list of mutants (`make mutate`).

Each mutant is one small semantic change to the source (a sign flip, a dropped term, a
state-machine hole, an off-by-one, a loosened tolerance), with the tests that should catch
it. The runner applies one mutant at a time to the working tree, rebuilds and reinstalls
incrementally when it touches C++ (the Python files are copied into the installed package),
runs those tests, records killed (the tests fail) or survived, and restores the file. It
prints the score and every survivor, and writes the table to docs/generated/mutation/MUTATION.md.

    .venv/bin/python tools/mutate.py [--only SUBSTRING] [--out docs/generated/mutation/MUTATION.md]

A mutant whose text is not found any more fails the run: the list must follow the code.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PY = ROOT / ".venv" / "bin" / "python"

# (id, file, original text, mutated text, what it breaks, tests: pytest arguments)
MUTANTS = [
    # ---- rigid body
    ("rb-gyro", "fmus/rigid_body/rigid_body.cpp", "(tau - w.cross(J.cwiseProduct(w)))",
     "(tau + w.cross(J.cwiseProduct(w)))", "sign of the gyroscopic term of eq. (3)", ["fmus/rigid_body/tests"]),
    ("rb-drag-moment", "fmus/rigid_body/rigid_body.cpp", "+ tau_d - k_d * w;", "- k_d * w;",
     "the drag moment r_w x f_d dropped", ["fmus/rigid_body/tests"]),
    ("rb-kd-sign", "fmus/rigid_body/rigid_body.cpp", "+ tau_d - k_d * w;", "+ tau_d + k_d * w;",
     "the paper's feedback torque tau_c with the wrong sign", ["tests/robot/test_reproduce.py", "-k", "fig8"]),
    ("rb-gravity-frame", "fmus/rigid_body/rigid_body.cpp", "R.transpose() * Vector3d(0.0, 0.0, -m * g)",
     "R * Vector3d(0.0, 0.0, -m * g)", "gravity in the wrong frame", ["fmus/rigid_body/tests"]),
    # ---- the shared runner and the FMI layer
    ("runner-tolerance", "fmus/common/integrators.hpp", "kStepTolerance = 1e-9;", "kStepTolerance = 1e-12;",
     "a step 1e-12 too long split in two", ["tests/fmi/test_time_grid.py"]),
    ("runner-snap", "fmus/common/runner.hpp", "if (std::fabs(sub - hmax) <= kStepTolerance * hmax) sub = hmax;",
     "", "internal steps not snapped to the limit", ["tests/crosstool/test_crosscheck.py", "-k", "flight-test"]),
    ("glue-dostep-terminated", "fmus/common/fmi2_glue.hpp", "constexpr unsigned fmi2DoStep = kStep;",
     "constexpr unsigned fmi2DoStep = kStep | kTerminated;", "fmi2DoStep allowed after fmi2Terminate",
     ["tests/fmi/test_fuzz_fmi.py"]),
    ("glue-getstate-error", "fmus/common/fmi_instance.hpp",
     "constexpr unsigned kSaveStates = kInstantiated | kInitialization | kStep | kTerminated;",
     "constexpr unsigned kSaveStates = kInstantiated | kInitialization | kStep | kTerminated | kError;",
     "fmi2GetFMUstate allowed in the error state", ["tests/fmi/test_fuzz_fmi.py"]),
    ("glue-deserialize-validate", "fmus/common/runner.hpp",
     'if (auto e = validate(s); !e.empty()) return "serialized state refused: " + e;', "",
     "a deserialized state accepted without its values checked", ["tests/hostile/test_states.py", "-k", "crafted"]),
    ("glue-deserialize-checksum", "fmus/common/runner.hpp",
     "if (h.checksum != checksum(data + sizeof h, sizeof(Snapshot)))", "if (false)",
     "a damaged state accepted", ["tests/hostile/test_states.py", "-k", "damaged"]),
    ("runner-init-nonfinite", "fmus/common/runner.hpp",
     "if (const auto* v = nonfinite_output()) {\n      std::string e = diverged(*v, \"on initializing",
     "if (const auto* v = false ? nonfinite_output() : nullptr) {\n      std::string e = diverged(*v, \"on initializing",
     "outputs read in Initialization Mode not checked for finiteness",
     ["tests/fmi/test_fmi_layer.py", "-k", "initialization_mode_are_finite"]),
    ("glue-registry", "fmus/common/fmi_instance.hpp", "    if (!r.live.count(c)) {", "    if (false) {",
     "a handle that is not a live instance used", ["tests/hostile/test_states.py", "-k", "handles"]),
    ("glue-mode-word", "fmus/common/fmi_instance.hpp", "if (!(word & kSaveStates) || (word & (word - 1)) != 0)",
     "if (!(word & kSaveStates))", "a mode word naming two states accepted",
     ["tests/hostile/test_states.py", "-k", "crafted"]),
    # ---- controller
    ("ctl-on-grid", "fmus/controller/controller.cpp", "return std::fabs(tk - t) <= time_tolerance(t) ? tk : t;",
     "return t;", "the importer's rounded time reaches the drive phase", ["tests/fmi/test_time_grid.py"]),
    ("ctl-first-command", "fmus/controller/controller.cpp", "  command(t0, control_period, false);",
     "  command(t0 - 0.5 * control_period, control_period, false);",
     "the first command half a period early", ["tests/robot/test_sweep_rows.py", "-k", "phase"]),
    ("ctl-piezo-damping", "fmus/controller/controller.cpp", "- 2.0 * z * wn * s[2 * k + 1];",
     "+ 2.0 * z * wn * s[2 * k + 1];", "negative actuator damping", ["fmus/controller/tests"]),
    ("ctl-heading-direction", "fmus/controller/controller.cpp", "delta = (r_sat >= 0.0 ? -0.5 : 0.5) * kPi;",
     "delta = (r_sat >= 0.0 ? 0.5 : -0.5) * kPi;", "the heading loop wriggling the wrong way",
     ["tests/robot/test_heading.py", "-k", "steps_settle"]),
    ("ctl-heading-wrap", "fmus/controller/controller.cpp", "const double e = std::remainder(yaw_setpoint - yaw_m, 2.0 * kPi);",
     "const double e = yaw_setpoint - yaw_m;", "the heading error not taken the short way",
     ["tests/robot/test_heading.py", "-k", "short_way"]),
    ("ctl-heading-integral", "fmus/controller/controller.cpp",
     "int_heading = clip(int_heading + heading_integral_gain * e * h, -heading_rate_max, heading_rate_max);",
     "int_heading = 0.0;", "the heading loop without its integral",
     ["tests/robot/test_heading.py", "-k", "steady_yaw_torque"]),
    ("ctl-thrust-saturated", "fmus/controller/controller.cpp", "|| torque_sat || thrust_sat) ? 1 : 0;",
     "|| torque_sat) ? 1 : 0;", "a clipped thrust not reported as saturated",
     ["fmus/controller/tests", "-k", "thrust_limit"]),
    ("ctl-first-thrust-limit", "fmus/controller/controller.cpp",
     "thrust = std::min(thrust, thrust_limit * mass * g);", "", "the first flight command past the thrust limit",
     ["fmus/controller/tests", "-k", "thrust_limit"]),
    ("ctl-wings-swapped", "fmus/controller/controller.cpp", "amp[0] = P + 0.5 * Pd;\n  amp[1] = P - 0.5 * Pd;",
     "amp[0] = P - 0.5 * Pd;\n  amp[1] = P + 0.5 * Pd;", "the roll command's amplitudes given to the wrong wings",
     ["fmus/controller/tests"]),
    ("ctl-windup", "fmus/controller/controller.cpp", "if (std::fabs(tx) < torque_limit) int_roll += er * h;",
     "int_roll += er * h;", "the roll integrator winding up while the torque is clipped",
     ["fmus/controller/tests", "-k", "clipped"]),
    ("ctl-windup-altitude", "fmus/controller/controller.cpp", "if (thrust == thrust_clipped) int_z += ez * h;",
     "int_z += ez * h;", "the altitude integrator winding up while the thrust is clipped",
     ["fmus/controller/tests", "-k", "clipped"]),
    ("ctl-notch-b1", "fmus/controller/controller.cpp", "notch.b1 = 2.0 * (c - a) / d;", "notch.b1 = 2.0 * (a - c) / d;",
     "the notch's zeros off its frequency", ["fmus/controller/tests"]),
    # ---- wings
    ("qs-right-mirror-fx", "fmus/wing_aero/quasi_steady.cpp", "f[0] = l.force.x() + r.force.x();",
     "f[0] = l.force.x() - r.force.x();", "the right wing's fore-aft force mirrored wrongly",
     ["fmus/wing_aero/tests"]),
    ("qs-body-root-rotation", "fmus/wing_aero/blade_element.cpp",
     "Vector3d(body->vel + body->omega.cross(root))", "Vector3d(body->vel)",
     "the wing root's velocity from the body's rotation dropped", ["fmus/wing_aero/tests"]),
    ("qs-body-mirror", "fmus/wing_aero/quasi_steady.cpp", "buf = w == 0 ? b : b.mirrored();", "buf = b;",
     "the right wing sees the body's motion unmirrored", ["fmus/wing_aero/tests"]),
    ("qs-added-mass-impulse", "fmus/wing_aero/blade_element.cpp",
     "const double kf = full_added_mass ? 1.0 : 0.0;", "const double kf = 0.0;",
     "the impulse form's in-plane term -m_a W dn/dt dropped", ["fmus/wing_aero/tests", "-k", "numpy or impulse"]),
    ("qs-reaction-euler", "fmus/wing_aero/blade_element.cpp",
     "    out.force -= ab.cross(dP) + wb.cross(wb.cross(dP));", "    out.force -= wb.cross(wb.cross(dP));",
     "the Euler force of the body's angular acceleration on the wings' displacement dropped (the reaction gains a "
     "mean)", ["fmus/wing_aero/tests/test_wing_inertia.py", "-k", "rocking"]),
    ("qs-reaction-inertia-change", "fmus/wing_aero/blade_element.cpp",
     "    out.torque -= dI * ab + wb.cross(dI * wb);", "    out.torque -= wb.cross(dI * wb);",
     "the torque of the wings' changing inertia in the body's angular acceleration dropped",
     ["fmus/wing_aero/tests/test_wing_inertia.py", "-k", "rocking"]),
    ("qs-reaction-specific-force", "fmus/wing_aero/blade_element.cpp",
     "    out.torque -= dP.cross(body->specific_force);", "    out.torque += dP.cross(body->specific_force);",
     "the moment of gravity and the CM's acceleration on the wings' displacement with its sign flipped",
     ["fmus/wing_aero/tests/test_wing_inertia.py", "-k", "rocking"]),
    ("qs-hinge-root-acceleration", "fmus/wing_aero/blade_element.cpp", "    inertial += M_y * a_root.dot(f.n);",
     "    inertial += M_y * a_root.dot(f.c);", "the hinge's share of the root's acceleration along the chord, not "
     "the normal", ["fmus/wing_aero/tests/test_wing_inertia.py", "-k", "hinge_equation"]),
    ("qs-hinge-body-alpha", "fmus/wing_aero/blade_element.cpp",
     "    f.domega_sd += body->alpha + body->omega.cross(f.omega_sd);", "    f.domega_sd += body->omega.cross(f.omega_sd);",
     "the wing's angular acceleration without the body's", ["fmus/wing_aero/tests/test_wing_inertia.py", "-k",
                                                              "hinge_equation"]),
    ("rb-accelerations-loads", "fmus/rigid_body/rigid_body.cpp", "  set_accelerations(true);\n",
     "  set_accelerations(false);\n", "the body's angular acceleration and specific force given without its loads",
     ["fmus/rigid_body/tests", "-k", "accelerations"]),
    ("qs-added-mass-translation", "fmus/wing_aero/blade_element.cpp",
     "    dw0 = (body->omega.cross(u0) + body->alpha.cross(root)).dot(f.n) + u0.dot(dn);",
     "    dw0 = (body->omega.cross(u0) + body->alpha.cross(root)).dot(f.n);",
     "the added mass of a translating body misses the turning of n", ["fmus/wing_aero/tests", "-k", "translational"]),
    ("qs-spar-fraction", "fmus/wing_aero/blade_element.cpp",
     "const double sigma = (1.0 - spar_fraction) * mass / area;", "const double sigma = mass / area;",
     "the spar's share of the wing mass ignored", ["fmus/wing_aero/tests", "-k", "equation_of_motion"]),
    ("qs-strip-cop-side", "fmus/wing_aero/blade_element.cpp",
     "return uc <= 0.0 ? cop : 1.0 - cop;", "return cop;",
     "a wing whose flow comes from the trailing edge keeps its centre of pressure behind the leading edge",
     ["fmus/wing_aero/tests", "-k", "numpy_strip"]),
    ("qs-strip-lift-term", "fmus/wing_aero/blade_element.cpp",
     "const double kc = -0.5 * rho * (2.0 * CL_max + CD_0)", "const double kc = -0.5 * rho * (CL_max + CD_0)",
     "the strips' lift half counted in their normal force", ["fmus/wing_aero/tests", "-k", "numpy_strip"]),
    ("qs-angle-reduction", "fmus/wing_aero/quadrant_angle.hpp",
     "const double angle = (upper ? kPi4 : 0.0) + t * p;", "const double angle = t * p;",
     "the angle above pi/8 loses the pi/4 of its reduction", ["fmus/wing_aero/tests/test_quadrant_angle.py"]),
    ("sa-yaw-damping", "fmus/wing_aero/stroke_averaged.hpp", "torque_z = dtz_dwz * omega_z;", "torque_z = 0.0;",
     "the stroke-averaged wings' yaw damping dropped", ["tests/robot/test_coupled.py", "fmus/wing_aero/tests"]),
    ("loop-links-dropped", "python/wriggle/monolithic_loop.hpp",
     "        if (auto e = parts[L.dst]->set_real(L.dst_vr, v); !e.empty()) return e;\n", "",
     "the monolithic loop does not move the linked values", ["tests/engine/test_loop.py", "-k", "monolithic"]),
    # ---- the analysis, the master, crosscheck, sweeps, systems (Python: no rebuild)
    ("an-amplitude", "python/wriggle/analysis.py", "R = 2.0 * self.H[\"roll\"] / self.nH",
     "R = 1.0 * self.H[\"roll\"] / self.nH", "the roll amplitude halved", ["tests/robot/test_analysis.py"]),
    ("an-linearity", "python/wriggle/analysis.py", "LINEARITY = 0.10 ", "LINEARITY = 10.0 ",
     "an accelerating yaw reported as a mean rate", ["tests/robot/test_analysis.py"]),
    ("an-second-order-sign", "python/wriggle/analysis.py",
     "return -0.5 * A1 * A2 * (2.0 * math.pi * F) * math.sin(phase)",
     "return 0.5 * A1 * A2 * (2.0 * math.pi * F) * math.sin(phase)", "the second-order prediction's sign",
     ["tests/robot/test_analysis.py"]),
    ("an-kinematic-tan", "python/wriggle/analysis.py", "np.tan(roll) * dpitch / np.cos(pitch)",
     "np.sin(roll) * dpitch", "the kinematic prediction cut to second order", ["tests/robot/test_analysis.py"]),
    ("master-decimation", "python/orchestrator/observers.py", "rows[(-i_first) % self.every::self.every",
     "rows[0::self.every", "CSV rows off the grid-absolute points", ["tests/robot/test_analysis.py"]),
    ("cc-tolerance", "python/orchestrator/crosscheck.py", "RTOL = 1e-9", "RTOL = 1.0",
     "agreement called at any difference", ["tests/crosstool/test_crosscheck.py", "-k", "sees"]),
    ("cc-refusal", "python/orchestrator/crosscheck.py", "        if e is not None:",
     "        if False:", "a window before the wriggle accepted", ["tests/crosstool/test_crosscheck.py", "-k", "refused"]),
    ("sweep-order", "python/orchestrator/sweep.py", "for f in done:\n                    record(pending.pop(f), f.result())",
     "for f in done:\n                    record(min([pending.pop(f)] + list(pending.values())), f.result())",
     "pool rows stored in completion order", ["tests/engine/test_sweep.py", "-k", "unequal"]),
    ("derive-sign", "python/wriggle/derivations.py", '"rigid_body.omega0_y": -T0 * math.cos(d) / (J2 * w)',
     '"rigid_body.omega0_y": T0 * math.cos(d) / (J2 * w)', "the zero-mean start's pitch rate sign",
     ["tests/robot/test_sweep_rows.py", "-k", "phase"]),
    ("ssp-derivations-lost", "python/orchestrator/ssp.py", "            s.add_derivation(d.get(\"name\"))",
     "            pass", "derivations not re-attached when an SSP is read",
     ["tests/robot/test_sweep_rows.py", "-k", "phase"]),
    ("gs-order", "python/orchestrator/plan.py",
     "if output_depends_on_inputs(system.components[k.src], k.src_var):",
     "if output_depends_on_inputs(system.components[k.dst], k.dst_var):",
     "Gauss-Seidel ordered by the destination's feedthrough",
     ["tests/engine/test_loop.py", "-k", "monolithic or kernel"]),
    ("reuse-unclean-kept", "python/orchestrator/reuse.py", "if clean and not inst.failed and self._folder is not None:",
     "if self._folder is not None:", "the instances of a failed run kept for the next",
     ["tests/engine/test_reuse.py", "-k", "clean"]),
    ("reuse-settings-stay", "python/orchestrator/system.py", "parameters=copy.deepcopy(self.parameters)",
     "parameters=self.parameters", "a point's settings left in the worker's system for the next point",
     ["tests/engine/test_reuse.py", "-k", "settings"]),
    ("sweep-cut-points", "python/orchestrator/sweep.py", "            if cut:  # the workers were signalled",
     "            if False:  # the workers were signalled", "a sweep whose workers were signalled called complete",
     ["tests/hostile/test_sweeps.py", "-k", "interrupted_sweep and workers"]),
    ("files-default-name", "python/wriggle/cli/common.py", 'pattern.format(default_name(system.name))',
     'pattern.format(system.name)', "a system's name deciding where results go",
     ["tests/hostile/test_files.py", "-k", "systems_name"]),
    ("ssp-confine", "python/orchestrator/ssp.py", "    if p.is_absolute() or (target != root and root not in target.parents):",
     "    if False:", "an SSP referring outside its archive", ["tests/hostile/test_files.py", "-k", "outside"]),
    ("files-bomb", "python/orchestrator/files.py", "        if declared > LIMITS.extract_bytes:", "        if False:",
     "an archive inflating past the limit before the byte count stops it",
     ["tests/hostile/test_files.py", "-k", "bounded"]),
    ("master-input-point", "python/orchestrator/plan.py",
     "i = max(i0, math.ceil((float(t) - origin) / step - 1e-9))",
     "i = max(i0, math.floor((float(t) - origin) / step + 1e-9))",
     "a signal applied one point early", ["tests/robot/test_heading.py", "-k", "mission"]),
    # ---- FMI 3.0, the one step loop, the exported system
    ("glue3-dostep-terminated", "fmus/common/fmi3_glue.hpp", "constexpr unsigned fmi3DoStep = kStep;",
     "constexpr unsigned fmi3DoStep = kStep | kTerminated;", "fmi3DoStep allowed after fmi3Terminate",
     ["tests/fmi/test_fmi3.py", "-k", "every_call"]),
    ("glue3-nvalues", "fmus/common/fmi3_glue.hpp", "  if (nvalues != nvr) return",
     "  if (false && nvalues != nvr) return", "an FMI 3 value array of the wrong length accepted",
     ["tests/fmi/test_fmi3.py", "-k", "bad_values"]),
    ("kernel-fmi3-nvalues", "python/orchestrator/native/schedule.hpp",
     "static_cast<int>(get_real3(instance, vr, nvr, out, n))",
     "static_cast<int>(get_real3(instance, vr, nvr, out, n + 1))", "the loop's FMI 3 reads with a wrong nValues",
     ["tests/fmi/test_fmi3.py", "-k", "system_of"]),
    ("kernel-ending-ignored", "python/orchestrator/native/schedule.hpp",
     "        if (ended && ending_.component < 0) {", "        if (false && ended && ending_.component < 0) {",
     "an FMU's end of the simulation ignored", ["tests/engine/test_reference_fmus.py", "-k", "ends_the_simulation"]),
    ("kernel-ending-last-row", "python/orchestrator/native/schedule.hpp",
     "          ending_pending_ = true;  // the others finish the step; point i + 1 is the last",
     "          return end(out, i);", "the row of the point where an FMU ended the simulation dropped",
     ["tests/engine/test_reference_fmus.py", "-k", "ends_the_simulation"]),
    ("values-unsigned-as-signed", "python/orchestrator/values.py", "        return cells.view(np.uint64).copy()",
     "        return cells.view(np.int64).copy()", "unsigned 64-bit values read as signed",
     ["tests/engine/test_reference_fmus.py", "-k", "every_fmi3_type"]),
    ("input-file-held-continuous", "python/orchestrator/input_file.py",
     '        continuous = v.type in ("Real", "Float32") and v.variability == "continuous"',
     "        continuous = False", "an input file's continuous inputs held instead of interpolated",
     ["tests/engine/test_reference_fmus.py", "-k", "every_fmi3_type"]),
    ("system-last-exchange", "python/orchestrator/native/system_fmu.cpp",
     "schedule_->run(t0_, h_, i_, i_ + n, 0, {}, 0);", "schedule_->run(t0_, h_, i_, i_ + n, 0, {}, n);",
     "the exported system's outputs not exchanged after its last step",
     ["tests/engine/test_export.py", "-k", "bit_for_bit or tenth"]),
    ("hover-start-newton-sign", "python/wriggle/hover.py", "x = x - np.linalg.solve(J, m)",
     "x = x + np.linalg.solve(J, m)", "the periodic start's Newton step taken the wrong way",
     ["tests/robot/test_hover.py", "-k", "hovers"]),
    ("controller-flapping-thrust", "fmus/controller/controller.cpp", "thrust = flapping_thrust * mass * g;", "",
     "the flapping mode's thrust command ignored (no hover trim)", ["tests/robot/test_hover.py", "-k", "hovers"]),
    ("counter-torque-peak-pitch", "python/wriggle/calibrate.py", "alpha = mid_stroke_angle_of_attack(beat, Phi0)",
     "alpha = math.pi / 2 - PSI_PEAK_TARGET", "the counter-torque reference at the peak pitch's angle of attack",
     ["fmus/wing_aero/tests/test_counter_torque.py"]),
    ("sa-damping-axis", "fmus/wing_aero/stroke_averaged.hpp", "force_y = dfy_dvy * vel_y + dfy_dwx * omega_x;",
     "force_y = dfy_dvy * vel_x + dfy_dwx * omega_x;", "a stroke-averaged damping term on the wrong axis",
     ["fmus/wing_aero/tests/test_stroke_averaged_damping.py"]),
    ("heading-amplitude-law", "fmus/controller/controller.cpp",
     "scale = std::sqrt(std::fabs(r_sat) / heading_rate_max);", "scale = std::fabs(r_sat) / heading_rate_max;",
     "the heading loop's wriggle amplitude linear in the rate command, not its square root",
     ["fmus/controller/tests/test_controller.py", "-k", "square_root"]),
    ("rb-disturbance-frame", "fmus/rigid_body/rigid_body.cpp",
     "Vector3d(t_in.x() + disturbance_x + disturbance_bias_x, t_in.y() + disturbance_y + disturbance_bias_y,\n"
     "                                t_in.z() + disturbance_z + disturbance_bias_z - yaw_damping * w.z())",
     "R.transpose() * Vector3d(disturbance_x + disturbance_bias_x, disturbance_y + disturbance_bias_y, "
     "disturbance_z + disturbance_bias_z) + Vector3d(t_in.x(), t_in.y(), t_in.z() - yaw_damping * w.z())",
     "the disturbance torque applied in the world frame", ["fmus/rigid_body/tests", "-k", "body_frame"]),
    ("ctl-notch-outer-loop", "fmus/controller/controller.cpp",
     "for (int k = 0; k < kFiltered; ++k) *x[k] = filter(k, *x[k]);",
     "for (int k = 0; k < 5; ++k) *x[k] = filter(k, *x[k]);",
     "the position and velocity feedback not notched at the flapping frequency",
     ["fmus/controller/tests/test_feedback_notch.py"]),
    ("sensors-rate-frame", "fmus/sensors/sensors.cpp",
     "const double raw[3] = {dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy};",
     "const double raw[3] = {dr, dp, dy};",
     "the motion-capture rates left as Euler-angle rates, not mapped to body axes",
     ["fmus/sensors/tests/test_sensors.py"]),
    ("sensors-rate-filter", "fmus/sensors/sensors.cpp",
     "1.0 - std::exp(-2.0 * kPi * rate_filter_frequency * dt)", "1.0 - std::exp(-rate_filter_frequency * dt)",
     "the rate filter's cutoff taken in rad/s, not Hz", ["fmus/sensors/tests/test_sensors.py"]),
    ("sensors-rate-latency", "fmus/sensors/sensors.cpp",
     "omega_x = rate_history[k][0]; omega_y = rate_history[k][1]; omega_z = rate_history[k][2];",
     "omega_x = rate_history[head][0]; omega_y = rate_history[head][1]; omega_z = rate_history[head][2];",
     "the motion-capture rates not delayed with the attitude", ["fmus/sensors/tests/test_sensors.py"]),
    ("wing-inertia-arm", "fmus/wing_aero/blade_element.cpp",
     "const Vector3d dh = root.cross(dL) + I * a + w.cross(I * w);", "const Vector3d dh = I * a + w.cross(I * w);",
     "the wings' inertial reaction taken about the root, not the CM", ["fmus/wing_aero/tests/test_wing_inertia.py"]),
    ("wing-inertia-coriolis", "fmus/wing_aero/blade_element.cpp", "out.force -= 2.0 * wb.cross(L);",
     "out.force -= wb.cross(L);", "half the Coriolis force of the wings' relative motion in a turning body",
     ["fmus/wing_aero/tests/test_wing_inertia.py"]),
    ("system-inner-time", "python/orchestrator/native/system_fmu.cpp", "    i_ += n;\n", "    i_ += 2 * n;\n",
     "the exported system's time counted twice a step", ["tests/engine/test_export.py", "-k", "wrong_steps or tenth"]),
    # ---- the catalogue, the algorithms, linearization, sine dwell, the FMUs' log, sweep rows
    ("cat-parameter-order", "python/wriggle/systems.py", "    for f in entry.parameters:\n",
     "    for f in reversed(entry.parameters):\n", "a system's parameter sets applied last to first",
     ["tests/robot/test_baseline.py", "-k", "quasi"]),
    ("alg-jacobi-as-gauss-seidel", "python/orchestrator/native/algorithm.hpp",
     "    for (std::size_t k = 0; k < n; ++k)\n      if (!links.get(k)) return false;\n"
     "    for (std::size_t k = 0; k < n; ++k)\n      if (!links.set(k)) return false;\n",
     "    for (std::size_t k = 0; k < n; ++k)\n      if (!links.get(k) || !links.set(k)) return false;\n",
     "Jacobi reading and writing each link in turn, as Gauss-Seidel does",
     ["tests/engine/test_algorithms.py", "-k", "feedthrough"]),
    ("lin-dead-time-ignored", "python/orchestrator/linear.py", "_integral_of_exp(A, interval - d)",
     "_integral_of_exp(A, interval)", "B taken over the whole interval, the input's dead time ignored",
     ["tests/engine/test_linear.py", "-k", "dead_time"]),
    ("lin-dead-time-count", "python/orchestrator/linear.py", "return float(moved[0] * step)",
     "return float((moved[0] + 1) * step)", "the dead time counted one step long",
     ["tests/engine/test_linear.py", "-k", "dead_time"]),
    ("sine-dwell-late-input", "python/orchestrator/sine_dwell.py", '{"inputs": {key: list(zip(t.tolist(), u.tolist()))}}',
     '{"inputs": {key: list(zip((t + h).tolist(), u.tolist()))}}', "the sine played one step after the times it is fitted at",
     ["tests/engine/test_sine_dwell.py", "-k", "closed_form"]),
    ("fmu-fatal-freed", "python/orchestrator/fmu.py", "                if self.fatal:\n                    return\n", "",
     "an FMU freed after it returned Fatal", ["tests/cli/test_fmu_log.py", "-k", "one_line"]),
    ("sweep-row-wriggle-start", "python/wriggle/sweep_rows.py",
     "        start = window[0] if window is not None else system.start_time\n",
     "        start = float(system.value(\"controller.wriggle_start_time\"))\n",
     "a summary row that reads the wriggle's start of a system that has no controller",
     ["tests/robot/test_sweep_rows.py", "-k", "without_a_controller"]),
    ("sweep-row-wriggle-of-a-hover", "python/wriggle/sweep_rows.py",
     "parse_all(list(system.metrics) + list(metrics), system), wriggle=has_wriggle(system))",
     "parse_all(list(system.metrics) + list(metrics), system), wriggle=True)",
     "a sweep of a controller without a wriggle reporting the wriggle summary",
     ["tests/robot/test_command_level.py", "-k", "sweep_of"]),
    ("metric-settling-late", "python/orchestrator/metrics.py", "return float(t[outside[-1] + 1] - t[0])",
     "return float(t[outside[-1]] - t[0])", "a settling time read at the last point outside the band, not the first in it",
     ["tests/engine/test_metrics.py", "-k", "settling"]),
    ("metric-rms-as-mean-square", "python/orchestrator/metrics.py", "return float(np.sqrt(np.mean(y * y)))",
     "return float(np.mean(y * y))", "the rms without its root", ["tests/engine/test_metrics.py", "-k", "definition"]),
    ("metric-overshoot-sign", "python/orchestrator/metrics.py", "(y - target) * math.copysign(1.0, step)",
     "(target - y) * math.copysign(1.0, step)", "the overshoot measured short of the target",
     ["tests/engine/test_metrics.py", "-k", "settling"]),
    ("metric-window-ignored", "python/orchestrator/metrics.py", "        t, x = t[m], x[m]\n", "",
     "a metric over the whole run instead of its window", ["tests/engine/test_metrics.py", "-k", "definition"]),
    ("shipping-parameters-lost", "python/orchestrator/shipping.py",
     '        system.parameters[inst] = dict(entry["parameters"])\n', "",
     "a Python component's settings not sent to the workers", ["tests/engine/test_metrics.py", "-k", "sweep"]),
    ("link-addition-dropped", "python/orchestrator/native/schedule.hpp",
     "L.values.buf[a.element] += a.values[k];", "(void)a;",
     "the sine on a connected input never added", ["tests/engine/test_sine_dwell.py", "-k", "connected"]),
    ("loop-gain-sign", "python/orchestrator/sine_dwell.py", "return -g / (1.0 + g) if g != -1",
     "return g / (1.0 - g) if g != 1", "the loop gain of a positive-feedback break", ["tests/engine/test_sine_dwell.py",
                                                                                     "-k", "loop_gain"]),
    ("result-mat-unsorted-time", "python/orchestrator/result_files.py", '"data_1": np.array([span]),',
     '"data_1": np.array([span[::-1]]),', "the .mat's time span reversed",
     ["tests/engine/test_result_files.py", "-k", "dymat"]),
    ("lin-log-series-sign", "python/orchestrator/linear.py", "add = term / k * (1 if k % 2 else -1)", "add = term / k",
     "the map's logarithm with every term of its series added", ["tests/engine/test_linear.py", "-k", "exactly"]),
    ("lin-one-sided-state", "python/orchestrator/linear.py",
     "plus, minus = once({param: x0[j] + d}, operating), once({param: x0[j] - d}, operating)",
     "plus, minus = once({param: x0[j] + d}, operating), once({param: x0[j]}, operating)",
     "a state perturbed one way and divided as if both", ["tests/engine/test_linear.py", "-k", "exactly"]),
    ("lin-operating-zero", "python/orchestrator/linear.py", "operating = dict(zip(inputs, u0))",
     "operating = dict.fromkeys(inputs, 0.0)", "the inputs held at zero instead of the operating point",
     ["tests/engine/test_linear.py", "-k", "operating_point"]),
    ("lin-no-feedthrough", "python/orchestrator/linear.py", "first[:, :n], first[:, n:], list(states)",
     "first[:, :n], 0.0 * first[:, n:], list(states)", "the outputs' D dropped",
     ["tests/engine/test_linear.py", "-k", "feeds"]),
    ("sine-fit-no-drift", "python/orchestrator/linear.py", "np.ones_like(t), (t - t.mean()) / T])",
     "np.ones_like(t), 0.0 * t])", "the sine fit without its slope, so a drift leaks into the gain",
     ["tests/engine/test_linear.py", "-k", "sine_fit"]),
    ("sine-fit-conjugate", "python/orchestrator/linear.py", "pu, py = complex(cu, -su), complex(cy, -sy)",
     "pu, py = complex(cu, su), complex(cy, -sy)", "the input's phasor conjugated: the phase off by twice the input's",
     ["tests/engine/test_sine_dwell.py", "-k", "closed_form"]),
    ("sine-window-whole-record", "python/orchestrator/linear.py", "sel = time >= end - T - 1e-12",
     "sel = time >= time[0]", "the fit over the whole record, its transient included",
     ["tests/engine/test_linear.py", "-k", "transient"]),
    ("pc-get-batch", "python/orchestrator/python_components.py", "            values[j] = x\n",
     "            values[0] = x\n", "a batch of outputs read into its first value",
     ["tests/engine/test_python_components.py", "-k", "exchange_like or batch"]),
    ("pc-set-batch", "python/orchestrator/python_components.py", "setattr(obj, names[vr[j]], values[j])",
     "setattr(obj, names[vr[j]], values[0])", "a batch of inputs set from its first value",
     ["tests/engine/test_python_components.py", "-k", "batch"]),
    ("pc-nonfinite-output", "python/orchestrator/python_components.py", "            if x - x != 0.0:  # (nan or inf)",
     "            if False:  # (nan or inf)", "a NaN output passed on as a value",
     ["tests/engine/test_python_components.py", "-k", "not_a_number"]),
    ("input-first-row-wins", "python/orchestrator/input_file.py", 'np.searchsorted(t, tp, side="right") - 1',
     'np.searchsorted(t, tp, side="left") - 1', "of two rows at one time, the first taken (a jump lost)",
     ["tests/engine/test_input_signals.py"]),
    ("sweep-identity-stop-time", "python/orchestrator/sweep.py", '"stop time": repr(self.stop_time), ', "",
     "a sweep's identity blind to its stop time", ["tests/engine/test_sweep.py", "-k", "identity or another_experiment"]),
    ("resume-other-experiment", "python/orchestrator/sweep_csv.py",
     "other = next((e for _, e in done.values() if e != self.identity), None)", "other = None",
     "a resume that takes the rows of another experiment", ["tests/engine/test_sweep.py", "-k", "another_experiment"]),
    ("resume-points-unchecked", "python/orchestrator/sweep_csv.py",
     "if not 0 <= k < len(points) or any(row[key] != float(points[k][key]) for key in self.keys):",
     "if not 0 <= k < len(points):", "a resume that takes a row of another grid point as this one's",
     ["tests/engine/test_sweep.py", "tests/hostile/test_sweeps.py", "-k", "resume"]),
    ("export-dependency-not-followed", "python/orchestrator/export.py",
     "                found |= of(*source[(inst, name)])  # no cycle: the plan refused algebraic loops\n", "",
     "an exported output's dependencies not followed through the connections",
     ["tests/engine/test_export.py", "-k", "declares_its_dependencies"]),
    ("drive-torques-swapped", "fmus/controller/controller.cpp",
     "      tx = torque_command_x;\n      ty = torque_command_y;",
     "      tx = torque_command_y;\n      ty = torque_command_x;", "the drive's roll and pitch commands swapped",
     ["tests/robot/test_command_level.py", "-k", "not slow"]),
    ("drive-negative-thrust", "fmus/controller/controller.cpp",
     "      ty = torque_command_y;\n    }\n    const double thrust_clipped = clip(thrust, 0.0, thrust_limit * mass * g);",
     "      ty = torque_command_y;\n    }\n    const double thrust_clipped = std::min(thrust, thrust_limit * mass * g);",
     "a negative thrust command passed to the drive", ["tests/robot/test_command_level.py", "-k", "negative_thrust"]),
    # ---- the Model Exchange driver
    ("me-event-left-side", "python/orchestrator/native/me_solvers.hpp",
     "  if (int st = at(hi, y_hi)) return st;\n  x_ = y_hi, z_ = z_hi, time_ = hi;",
     "  if (int st = at(lo, x_)) return st;\n  z_ = z_hi, time_ = lo;",
     "a state event handled on its near side, where the FMU sees no crossing", ["tests/engine/test_model_exchange.py"]),
    ("me-hermite-end-slope", "python/orchestrator/native/me_solvers.hpp", "h01 * y1[i] + h11 * h * f1[i];", "h01 * y1[i];",
     "the interpolant that locates events without its end slope", ["tests/engine/test_model_exchange.py"]),
    ("me-dopri-error", "python/orchestrator/native/me_solvers.hpp", "-17253.0 / 339200", "-17253.0 / 33920",
     "dopri5's error estimate no longer of fifth order", ["tests/engine/test_model_exchange.py"]),
    ("me-ros2-stage", "python/orchestrator/native/me_solvers.hpp", "k2[i] -= 2.0 * k1[i];", "k2[i] -= k1[i];",
     "ROS2's second stage with the wrong coefficient", ["tests/engine/test_model_exchange.py"]),
    ("me-states-not-reread", "python/orchestrator/native/model_exchange.hpp", "    if (values_changed && (st = get_states(x_)) > 1) return st;",
     "    if (false && values_changed && (st = get_states(x_)) > 1) return st;",
     "the states an event changed not read back", ["tests/engine/test_model_exchange.py"]),
    ("me-time-event-not-landed", "python/orchestrator/native/model_exchange.hpp",
     "if (next_defined_ && next_time_ <= end) target = std::max(time_, next_time_), at_time_event = true;",
     "if (next_defined_ && next_time_ <= end) at_time_event = true;",
     "a time event handled at the end of the step it falls in", ["tests/engine/test_model_exchange.py"]),
    ("me-nominal-ignored", "python/orchestrator/native/me_solvers.hpp", "  return s_.atol * nominal_[i] + s_.rtol", "  return s_.atol + s_.rtol",
     "atol not scaled by each state's nominal", ["tests/engine/test_model_exchange.py"]),
    ("me-input-event-ignored", "python/orchestrator/native/model_exchange.hpp", "      if (crossed(z_, zr_)) {\n        if (int st = event()) return st;",
     "      if (false) {\n        if (int st = event()) return st;", "an input that crosses an indicator is no event",
     ["tests/engine/test_model_exchange.py"]),
]


def install():
    r = subprocess.run(["make", "install"], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("build failed:\n" + r.stdout[-2000:] + r.stderr[-2000:])


def sync_python():
    site = next((ROOT / ".venv" / "lib").glob("python3*/site-packages/wriggle"))
    for src, dst in ((ROOT / "python" / "wriggle", site), (ROOT / "python" / "orchestrator", site / "orchestrator")):
        for f in src.rglob("*.py"):
            if src.name == "wriggle" and "orchestrator" in f.relative_to(src).parts:
                continue
            (dst / f.relative_to(src)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dst / f.relative_to(src))


def run_tests(args):
    r = subprocess.run([str(PY), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=1800)
    return r.returncode


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="run the mutants whose id contains this (or any of these, comma-separated)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "mutation" / "MUTATION.md"))
    args = ap.parse_args(argv)
    only = [o for o in (args.only or "").split(",") if o]
    mutants = [m for m in MUTANTS if not only or any(o in m[0] for o in only)]
    results = []
    t_start = time.perf_counter()
    for mid, rel, old, *_ in mutants:  # every mutant still matches the code, before any runs
        count = (ROOT / rel).read_text().count(old)
        if count != 1:
            raise SystemExit(f"mutant {mid}: the original text occurs {count} times in {rel}; update the list")
    for mid, rel, old, new, what, tests in mutants:
        path = ROOT / rel
        text = path.read_text()
        compiled = not rel.endswith(".py")
        t0 = time.perf_counter()
        try:
            path.write_text(text.replace(old, new))
            if compiled:
                install()
            else:
                sync_python()
            rc = run_tests(tests)
            status = "killed" if rc != 0 else "SURVIVED"
        except RuntimeError as exc:
            status, rc = "killed (does not build)", -1
            print(exc, file=sys.stderr)
        finally:
            path.write_text(text)
        results.append((mid, rel, what, " ".join(tests), status, time.perf_counter() - t0))
        print(f"  {mid:24s} {status:24s} {time.perf_counter() - t0:6.1f} s  {what}", flush=True)
    # back to the unmutated build
    if any(not m[1].endswith(".py") for m in mutants):
        install()
    sync_python()
    killed = sum(r[4].startswith("killed") for r in results)
    score = killed / len(results) if results else 0.0
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    lines = ["# Mutation testing", "",
             f"`.venv/bin/python tools/mutate.py` (`make mutate`) on commit {commit}, {time.strftime('%Y-%m-%d')}, "
             f"{time.perf_counter() - t_start:.0f} s: {killed} of {len(results)} curated mutants killed "
             f"({100 * score:.0f} %). Each is applied alone, rebuilt where it is C++, and run against the tests "
             "named; the list is in tools/mutate.py.", "",
             "| mutant | file | what it breaks | tests run | result |", "|---|---|---|---|---|"]
    for mid, rel, what, tests, status, _ in results:
        lines.append(f"| {mid} | {rel} | {what} | `{tests}` | {status} |")
    survivors = [r for r in results if not r[4].startswith("killed")]
    lines += ["", "Survivors: " + (", ".join(r[0] for r in survivors) if survivors else "none") + "."]
    if not args.only:
        Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if not survivors else 1


if __name__ == "__main__":
    sys.exit(main())
