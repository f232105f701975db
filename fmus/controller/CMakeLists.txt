wriggle_add_fmu(
  NAME FlightController
  CLASS wriggle::FlightController
  HEADER controller.hpp
  README README.md
  DOCS ../wing_aero/calibration.md
  SOURCES controller.cpp variables.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/fmus/wing_aero)
