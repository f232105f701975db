wriggle_add_fmu(
  NAME FlightController
  README README.md
  DOCS ../wing_aero/calibration.md
  SOURCES controller.cpp variables.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/fmus/wing_aero)
