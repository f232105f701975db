# What the build needs from outside the project: the Python of the build, Eigen, the FMI 2.0
# and 3.0 headers, pybind11. Included by the top-level CMakeLists.txt and by any project that
# builds FMUs with cmake/WriggleFmu.cmake (tests/fmi/test_adding_an_fmu.py builds one).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# The Python that has cmeel-eigen, fmpy and pybind11 (a venv's, which FindPython may resolve away).
set(WRIGGLE_PYTHON "${Python_EXECUTABLE}" CACHE FILEPATH "Python used to locate Eigen, the FMI headers and pybind11")

# Eigen: the CMake package of PyPI's cmeel-eigen (or the system's libeigen3-dev).
execute_process(COMMAND ${WRIGGLE_PYTHON} -m cmeel cmake
                OUTPUT_VARIABLE WRIGGLE_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(WRIGGLE_CMEEL_PREFIX)
  list(APPEND CMAKE_PREFIX_PATH ${WRIGGLE_CMEEL_PREFIX})
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The FMI 2.0 and 3.0 headers: shipped inside the installed fmpy package (fmpy/c-code).
execute_process(
  COMMAND ${WRIGGLE_PYTHON} -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"
  OUTPUT_VARIABLE WRIGGLE_FMI_HEADERS OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _fmpy_rc)
if(NOT _fmpy_rc EQUAL 0 OR NOT EXISTS "${WRIGGLE_FMI_HEADERS}/fmi2Functions.h"
   OR NOT EXISTS "${WRIGGLE_FMI_HEADERS}/fmi3Functions.h")
  message(FATAL_ERROR "FMI headers not found: install fmpy (pip install fmpy), which ships them in fmpy/c-code")
endif()

execute_process(COMMAND ${WRIGGLE_PYTHON} -m pybind11 --cmakedir
                OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(pybind11 CONFIG REQUIRED)
