# Builds every FMU that fmus/registry.json lists into a .fmu archive (FMI 2.0 and 3.0), the
# pybind11 module wriggle._models of the same model classes, and the engine's native parts
# (python/orchestrator/native: the compiled step loop and the exported-system FMU binary).
# Driven by scikit-build-core (pip install .); see README.md.
cmake_minimum_required(VERSION 3.20)
project(wriggle VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Several FMUs share code (fmus/common, Eigen); hidden symbols keep one FMU's copy from
# interposing another's when a master loads them all into one process.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# No contraction of a*b+c into FMA: the FMU and the Python module must step bit for bit alike.
# sqrt sets no errno and floating-point operations raise no traps (none is read), so loops with
# them vectorise; neither changes a computed value.
add_compile_options(-ffp-contract=off -fno-math-errno -fno-trapping-math -Wall -Wextra)

# make sanitize: the models, the FMI glue and harnesses (tests/sanitize), under AddressSanitizer
# and UndefinedBehaviorSanitizer (WRIGGLE_SANITIZE) or plain for valgrind; not part of the package.
option(WRIGGLE_HARNESSES "build the test harnesses instead of the Python module" OFF)
option(WRIGGLE_SANITIZE "with WRIGGLE_HARNESSES: build under ASan and UBSan" OFF)
if(WRIGGLE_SANITIZE)
  set(WRIGGLE_HARNESSES ON)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
elseif(WRIGGLE_HARNESSES)
  add_compile_options(-g -O1)
endif()

# WRIGGLE_ENGINE_ONLY (WRIGGLE_ENGINE_ONLY=1 pip install .): the engine alone, its compiled step
# loop and the exported-system binary, without the robot's FMUs, registry or model module.
option(WRIGGLE_ENGINE_ONLY "build the co-simulation engine's native parts alone" OFF)
if(WRIGGLE_ENGINE_ONLY)
  set(WRIGGLE_ZIG OFF)
endif()

include(cmake/WriggleDependencies.cmake)  # Python, Eigen, the FMI headers, pybind11

include(cmake/WriggleFmu.cmake)

# The FMUs: one folder and one entry of fmus/registry.json each.
if(NOT WRIGGLE_ENGINE_ONLY)
  wriggle_read_registry(${CMAKE_SOURCE_DIR}/fmus/registry.json)
  foreach(folder ${WRIGGLE_FMU_FOLDERS})
    add_subdirectory(fmus/${folder})
  endforeach()
  install(FILES ${CMAKE_SOURCE_DIR}/fmus/registry.json DESTINATION wriggle)
endif()

# The engine's native parts: the step loop (schedule.hpp) serves both.
set(WRIGGLE_NATIVE_DIR ${CMAKE_SOURCE_DIR}/python/orchestrator/native)
set(_sys_src ${WRIGGLE_NATIVE_DIR}/system_fmu.cpp)
set(_sys_out ${CMAKE_BINARY_DIR}/system_fmu/binaries)
file(GLOB _sys_headers CONFIGURE_DEPENDS ${WRIGGLE_NATIVE_DIR}/*.hpp ${WRIGGLE_COMMON_DIR}/*.hpp)
if(WRIGGLE_ZIG)  # the binary of the FMUs `wriggle export` writes: a master on the FMI 2.0 C API
  foreach(platform linux64 win64)
    set(out ${_sys_out}/${platform}/WriggleSystem${WRIGGLE_SUFFIX_${platform}})
    wriggle_zig_library(OUTPUT ${out} PLATFORM ${platform} SOURCES ${_sys_src} EXPORTS ${WRIGGLE_FMI2_EXPORTS}
                        INCLUDES ${WRIGGLE_FMI_HEADERS} ${WRIGGLE_COMMON_DIR} ${WRIGGLE_NATIVE_DIR}
                        DEPENDS ${_sys_headers} COMMENT "Compiling the exported-system FMU binary for ${platform}")
    list(APPEND _sys_binaries ${out})
    install(FILES ${out} DESTINATION wriggle/orchestrator/system_fmu/binaries/${platform})
  endforeach()
  add_custom_target(wriggle_system_fmu ALL DEPENDS ${_sys_binaries})
elseif(NOT WRIGGLE_HARNESSES)
  add_library(WriggleSystem SHARED ${_sys_src})
  target_include_directories(WriggleSystem PRIVATE ${WRIGGLE_FMI_HEADERS} ${WRIGGLE_COMMON_DIR} ${WRIGGLE_NATIVE_DIR})
  target_link_options(WriggleSystem PRIVATE -Wl,--no-undefined -Wl,-Bsymbolic -static-libstdc++ -static-libgcc
                      -Wl,--version-script=${WRIGGLE_FMI2_EXPORTS})
  target_link_libraries(WriggleSystem PRIVATE ${CMAKE_DL_LIBS})
  set_target_properties(WriggleSystem PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${_sys_out}/linux64)
  install(TARGETS WriggleSystem LIBRARY DESTINATION wriggle/orchestrator/system_fmu/binaries/linux64)
endif()

get_property(_model_libs GLOBAL PROPERTY WRIGGLE_MODEL_LIBS)
if(WRIGGLE_HARNESSES)
  add_executable(sanitize_flight tests/sanitize/flight_main.cpp)
  target_include_directories(sanitize_flight PRIVATE ${CMAKE_SOURCE_DIR}/python/wriggle ${WRIGGLE_GENERATED_DIR})
  target_link_libraries(sanitize_flight PRIVATE ${_model_libs})
  set_target_properties(sanitize_flight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
  add_executable(runner_check tests/sanitize/runner_main.cpp)
  target_include_directories(runner_check PRIVATE ${WRIGGLE_COMMON_DIR})
  target_link_libraries(runner_check PRIVATE Eigen3::Eigen)
  set_target_properties(runner_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
  return()
endif()

# No link-time optimisation for the two Python modules (pybind11's default): each is one
# translation unit, whose static libraries are not LTO objects, so it gained nothing and its
# link was a tenth of the whole build.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)

# The Python module of the same model classes (python/wriggle/_models.cpp binds every one).
if(NOT WRIGGLE_ENGINE_ONLY)
  pybind11_add_module(_models python/wriggle/_models.cpp)
  target_link_libraries(_models PRIVATE ${_model_libs})
  target_include_directories(_models PRIVATE ${WRIGGLE_COMMON_DIR} ${WRIGGLE_GENERATED_DIR})
  install(TARGETS _models LIBRARY DESTINATION wriggle)
endif()

# The master's compiled step loop, beside the master it serves.
pybind11_add_module(_kernel ${WRIGGLE_NATIVE_DIR}/kernel.cpp)
target_include_directories(_kernel PRIVATE ${WRIGGLE_FMI_HEADERS} ${WRIGGLE_NATIVE_DIR})
install(TARGETS _kernel LIBRARY DESTINATION wriggle/orchestrator)
