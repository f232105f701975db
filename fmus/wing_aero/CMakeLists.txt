wriggle_add_fmu(
  NAME WingAeroQuasiSteady
  README README.md
  DOCS calibration.md
  SOURCES blade_element.cpp quasi_steady.cpp variables_quasi_steady.cpp)
wriggle_add_fmu(
  NAME WingAeroStrokeAveraged
  README README.md
  DOCS calibration.md
  SOURCES variables_stroke_averaged.cpp)
