wriggle_add_fmu(
  NAME Sensors
  README README.md
  SOURCES sensors.cpp variables.cpp)
