wriggle_add_fmu(
  NAME FlightController
  CLASS wriggle::FlightController
  HEADER controller.hpp
  README README.md
  SOURCES controller.cpp variables.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/fmus/wing_aero)
