# wriggle_add_fmu(NAME <modelIdentifier> CLASS <C++ class> HEADER <header> README <file>
#                 SOURCES <model sources...> [INCLUDES <extra include folders...>]
#                 [DOCS <more documentation files the README refers to...>])
#
# From one model class and its variable table, builds:
#   <NAME>_model     static library of the physics (also linked into the Python module)
#   sources/         the FMU's sources, flat (cmake/stage_sources.py): the model, the glue of
#                    fmus/common, the FMI headers, Eigen; every shipped binary is built from it
#   binaries/        with the Zig toolchain of PyPI's ziglang (WRIGGLE_ZIG): linux64/<NAME>.so
#                    for glibc 2.17 and later, no libstdc++ needed (libc++ linked in), and
#                    win64/<NAME>.dll; without Zig, linux64 only, by this compiler (not portable)
#   <NAME>_describe  tool that writes modelDescription.xml and documentation/ from the table
#   <NAME>.fmu       the zipped FMI 2.0 FMU in ${CMAKE_BINARY_DIR}/fmus, installed to wriggle/fmus
#   fmi3/<NAME>.fmu  the FMI 3.0 FMU of the same model (fmi3_glue.hpp; binaries/x86_64-linux and
#                    x86_64-windows; sources/buildDescription.xml), installed to wriggle/fmus/fmi3
set(WRIGGLE_COMMON_DIR ${CMAKE_CURRENT_LIST_DIR}/../fmus/common)
get_filename_component(WRIGGLE_COMMON_DIR ${WRIGGLE_COMMON_DIR} ABSOLUTE)
set(WRIGGLE_FMI2_EXPORTS ${CMAKE_CURRENT_LIST_DIR}/fmi2_exports.map)
set(WRIGGLE_FMI3_EXPORTS ${CMAKE_CURRENT_LIST_DIR}/fmi3_exports.map)
set(WRIGGLE_STAGE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/stage_sources.py)

# The Zig toolchain (PyPI's ziglang, a build requirement) cross-compiles the shipped binaries:
# glibc 2.17 is the manylinux2014 baseline; baseline x86_64 (SSE2) like the host build, no FMA
# contraction, so every binary steps bit for bit like the Python module (tests/test_portable.py).
option(WRIGGLE_ZIG "build the FMUs' binaries with the Zig toolchain (portable linux64 and win64)" ON)
set(WRIGGLE_ZIG_FLAGS -std=c++17 -O3 -DNDEBUG -g0 -s -mcpu=baseline -ffp-contract=off
    -fvisibility=hidden -fvisibility-inlines-hidden)
if(WRIGGLE_ZIG AND NOT WRIGGLE_HARNESSES)
  execute_process(COMMAND ${WRIGGLE_PYTHON} -m ziglang version
                  OUTPUT_VARIABLE WRIGGLE_ZIG_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _zig_rc ERROR_QUIET)
  if(NOT _zig_rc EQUAL 0)
    message(WARNING "ziglang not found in ${WRIGGLE_PYTHON} (pip install ziglang): the FMUs get "
                    "linux64 binaries of this compiler only, which need this machine's glibc")
    set(WRIGGLE_ZIG OFF)
  else()
    message(STATUS "FMU binaries: Zig ${WRIGGLE_ZIG_VERSION} (linux64 for glibc 2.17, win64)")
  endif()
else()
  set(WRIGGLE_ZIG OFF)
endif()

# One FMI version's FMU of the model (called by wriggle_add_fmu, whose variables it reads):
# its sources/, binaries, model description, documentation and archive.
function(_wriggle_fmu_version V)
  if(V STREQUAL "2")
    set(stage ${CMAKE_BINARY_DIR}/fmu_stage/${FMU_NAME})
    set(archive_dir ${CMAKE_BINARY_DIR}/fmus)
    set(install_dir wriggle/fmus)
    set(linux linux64)
    set(windows win64)
    set(exports ${WRIGGLE_FMI2_EXPORTS})
    set(lib ${FMU_NAME})
  else()  # FMI 3: the platform tuples of FMI 3.0 sec. 2.5.1.1
    set(stage ${CMAKE_BINARY_DIR}/fmu_stage/fmi3/${FMU_NAME})
    set(archive_dir ${CMAKE_BINARY_DIR}/fmus/fmi3)
    set(install_dir wriggle/fmus/fmi3)
    set(linux x86_64-linux)
    set(windows x86_64-windows)
    set(exports ${WRIGGLE_FMI3_EXPORTS})
    set(lib ${FMU_NAME}_fmi3)
  endif()
  set(archive ${archive_dir}/${FMU_NAME}.fmu)
  configure_file(${WRIGGLE_COMMON_DIR}/fmi${V}_entry.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi${V}.cpp @ONLY)

  # sources/: the sources and what they include, flat
  set(src_abs)
  set(src_names)
  foreach(src ${FMU_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi${V}.cpp)
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(name ${src} NAME)
    list(APPEND src_abs ${abs})
    list(APPEND src_names ${name})
  endforeach()
  set(include_args -I ${CMAKE_CURRENT_SOURCE_DIR} -I ${WRIGGLE_COMMON_DIR})
  set(header_globs ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp ${WRIGGLE_COMMON_DIR}/*.hpp)
  foreach(inc ${FMU_INCLUDES})
    list(APPEND include_args -I ${inc})
    list(APPEND header_globs ${inc}/*.hpp)
  endforeach()
  file(GLOB headers CONFIGURE_DEPENDS ${header_globs})
  add_custom_command(
    OUTPUT ${stage}/sources/README.md
    COMMAND ${WRIGGLE_PYTHON} ${WRIGGLE_STAGE_SOURCES} --out ${stage}/sources --name ${FMU_NAME}
            --compiler ${CMAKE_CXX_COMPILER} --eigen ${EIGEN3_INCLUDE_DIR} --fmi ${WRIGGLE_FMI2_HEADERS} --fmi-version ${V}
            ${include_args} ${src_abs}
    DEPENDS ${src_abs} ${headers} ${WRIGGLE_STAGE_SOURCES}
    COMMENT "Staging ${FMU_NAME}'s sources (FMI ${V})")
  if(V STREQUAL "2")
    set(describe_args ${stage} ${readme} ${src_names})
  else()  # the sources are listed in sources/buildDescription.xml
    set(describe_args --fmi3 ${stage} ${readme})
  endif()
  set(staged)
  foreach(name ${src_names})
    list(APPEND staged ${stage}/sources/${name})
  endforeach()

  set(binaries binaries/${linux}/${FMU_NAME}.so)
  if(WRIGGLE_ZIG)
    add_custom_command(
      OUTPUT ${stage}/binaries/${linux}/${FMU_NAME}.so
      COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/binaries/${linux}
      COMMAND ${WRIGGLE_PYTHON} -m ziglang c++ -target x86_64-linux-gnu.2.17 ${WRIGGLE_ZIG_FLAGS} -fPIC -shared
              -Wl,--no-undefined -Wl,-Bsymbolic -Wl,--version-script=${exports}
              -I ${stage}/sources ${staged} -o ${stage}/binaries/${linux}/${FMU_NAME}.so
      DEPENDS ${stage}/sources/README.md ${exports}
      COMMENT "Compiling ${FMU_NAME} (FMI ${V}) for ${linux}, glibc 2.17, with Zig")
    add_custom_command(
      OUTPUT ${stage}/binaries/${windows}/${FMU_NAME}.dll
      COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/binaries/${windows}
      COMMAND ${WRIGGLE_PYTHON} -m ziglang c++ -target x86_64-windows-gnu ${WRIGGLE_ZIG_FLAGS} -shared
              -I ${stage}/sources ${staged} -o ${stage}/binaries/${windows}/${FMU_NAME}.dll
      COMMAND ${CMAKE_COMMAND} -E rm -f ${stage}/binaries/${windows}/${FMU_NAME}.lib ${stage}/binaries/${windows}/${FMU_NAME}.pdb
      DEPENDS ${stage}/sources/README.md
      COMMENT "Compiling ${FMU_NAME} (FMI ${V}) for ${windows} with Zig")
    list(APPEND binaries binaries/${windows}/${FMU_NAME}.dll)
    set(binary_depends ${stage}/binaries/${linux}/${FMU_NAME}.so ${stage}/binaries/${windows}/${FMU_NAME}.dll)
  else()  # this compiler's, for this machine
    add_library(${lib} SHARED ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi${V}.cpp)
    target_include_directories(${lib} PRIVATE ${WRIGGLE_FMI2_HEADERS})
    target_link_libraries(${lib} PRIVATE ${FMU_NAME}_model)
    # Self-contained binary: no unresolved symbols, the C++ runtime linked in, and calls
    # inside the library bound to the library's own definitions.
    target_link_options(${lib} PRIVATE -Wl,--no-undefined -Wl,-Bsymbolic -static-libstdc++ -static-libgcc
                        -Wl,--version-script=${exports})
    set_property(TARGET ${lib} APPEND PROPERTY LINK_DEPENDS ${exports})
    set_target_properties(${lib} PROPERTIES OUTPUT_NAME ${FMU_NAME} PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${stage}/binaries/${linux})
    set(binary_depends ${lib})
  endif()

  # documentation/README.md is the README without its source-tree notes (the describe tool
  # drops what lies between <!-- BEGIN source-tree --> and <!-- END source-tree -->), so that
  # the FMU's documentation names no file the FMU does not carry; DOCS files go beside it
  set(doc_outputs)
  set(doc_copies)
  foreach(doc ${FMU_DOCS})
    get_filename_component(doc_abs ${doc} ABSOLUTE)
    get_filename_component(doc_name ${doc} NAME)
    list(APPEND doc_outputs ${stage}/documentation/${doc_name})
    list(APPEND doc_copies COMMAND ${CMAKE_COMMAND} -E copy ${doc_abs} ${stage}/documentation/${doc_name})
    list(APPEND doc_members documentation/${doc_name})
    list(APPEND doc_depends ${doc_abs})
  endforeach()
  add_custom_command(
    OUTPUT ${stage}/modelDescription.xml ${stage}/documentation/index.html ${stage}/documentation/README.md
           ${doc_outputs}
    COMMAND ${FMU_NAME}_describe ${describe_args}
    ${doc_copies}
    DEPENDS ${FMU_NAME}_describe ${readme} ${doc_depends}
    COMMENT "Describing ${FMU_NAME} (FMI ${V}) from its variable table")
  add_custom_command(
    OUTPUT ${archive}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${archive_dir}
    COMMAND ${CMAKE_COMMAND} -E rm -f ${archive}
    COMMAND ${CMAKE_COMMAND} -E tar cf ${archive} --format=zip
            modelDescription.xml ${binaries} documentation/index.html documentation/README.md
            ${doc_members} sources
    WORKING_DIRECTORY ${stage}
    DEPENDS ${binary_depends} ${stage}/sources/README.md ${stage}/modelDescription.xml ${stage}/documentation/index.html
            ${stage}/documentation/README.md ${doc_outputs}
    COMMENT "Packing ${FMU_NAME}.fmu (FMI ${V})")
  add_custom_target(${FMU_NAME}_fmi${V}_fmu ALL DEPENDS ${archive})
  install(FILES ${archive} DESTINATION ${install_dir})

endfunction()

function(wriggle_add_fmu)
  cmake_parse_arguments(FMU "" "NAME;CLASS;HEADER;README" "SOURCES;INCLUDES;DOCS" ${ARGN})
  foreach(arg NAME CLASS HEADER README SOURCES)
    if(NOT FMU_${arg})
      message(FATAL_ERROR "wriggle_add_fmu: ${arg} is required")
    endif()
  endforeach()
  get_filename_component(readme ${FMU_README} ABSOLUTE)

  add_library(${FMU_NAME}_model STATIC ${FMU_SOURCES})
  target_include_directories(${FMU_NAME}_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${WRIGGLE_COMMON_DIR} ${FMU_INCLUDES})
  target_link_libraries(${FMU_NAME}_model PUBLIC Eigen3::Eigen)
  set_property(GLOBAL APPEND PROPERTY WRIGGLE_MODEL_LIBS ${FMU_NAME}_model)

  configure_file(${WRIGGLE_COMMON_DIR}/describe_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_describe.cpp @ONLY)
  add_executable(${FMU_NAME}_describe ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_describe.cpp)
  target_link_libraries(${FMU_NAME}_describe PRIVATE ${FMU_NAME}_model)

  _wriggle_fmu_version(2)
  _wriggle_fmu_version(3)

  if(WRIGGLE_HARNESSES)  # the FMU's entry points with a deterministic call-sequence fuzzer
    configure_file(${WRIGGLE_COMMON_DIR}/fuzz_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${FMU_NAME}.cpp @ONLY)
    add_executable(fuzz_${FMU_NAME} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${FMU_NAME}.cpp)
    target_include_directories(fuzz_${FMU_NAME} PRIVATE ${WRIGGLE_FMI2_HEADERS})
    target_link_libraries(fuzz_${FMU_NAME} PRIVATE ${FMU_NAME}_model)
    set_target_properties(fuzz_${FMU_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
    # the same for the FMI 3 entry points (fmi3_exports.hpp, as the FMI 3 binary has them)
    configure_file(${WRIGGLE_COMMON_DIR}/fuzz_fmi3_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/fuzz_fmi3_${FMU_NAME}.cpp @ONLY)
    add_executable(fuzz_fmi3_${FMU_NAME} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_fmi3_${FMU_NAME}.cpp)
    target_include_directories(fuzz_fmi3_${FMU_NAME} PRIVATE ${WRIGGLE_FMI2_HEADERS})
    target_link_libraries(fuzz_fmi3_${FMU_NAME} PRIVATE ${FMU_NAME}_model)
    set_target_properties(fuzz_fmi3_${FMU_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
  endif()
endfunction()
