wriggle_add_fmu(
  NAME Sensors
  CLASS wriggle::Sensors
  HEADER sensors.hpp
  README README.md
  SOURCES sensors.cpp variables.cpp)
