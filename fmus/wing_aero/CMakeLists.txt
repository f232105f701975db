wriggle_add_fmu(
  NAME WingAeroQuasiSteady
  CLASS wriggle::WingAeroQuasiSteady
  HEADER quasi_steady.hpp
  README README.md
  DOCS calibration.md
  SOURCES blade_element.cpp quasi_steady.cpp variables_quasi_steady.cpp)
wriggle_add_fmu(
  NAME WingAeroStrokeAveraged
  CLASS wriggle::WingAeroStrokeAveraged
  HEADER stroke_averaged.hpp
  README README.md
  DOCS calibration.md
  SOURCES variables_stroke_averaged.cpp)
