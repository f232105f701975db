# The build of the FMUs, from fmus/registry.json and each FMU folder's CMakeLists.txt:
#
# wriggle_read_registry(<registry.json>)
#   reads the registry: WRIGGLE_FMU_FOLDERS (the folders to add), each model's class and header,
#   and writes ${WRIGGLE_GENERATED_DIR}/wriggle_models.hpp (every model's header, the X-macro
#   WRIGGLE_MODELS(X) over their classes, the port groups), which the Python binding and the
#   sanitizer's flight include.
#
# wriggle_add_fmu(NAME <modelIdentifier> README <file> SOURCES <model sources...>
#                 [INCLUDES <extra include folders...>] [DOCS <files the README refers to...>])
#   from one model class and its variable table (its registry entry names the class and header):
#   <NAME>_model     static library of the physics (also linked into the Python module)
#   sources/         the FMU's sources, flat (cmake/stage_sources.py): the model, the FMI layer of
#                    fmus/common, the FMI headers, Eigen; every shipped binary is built from it
#   binaries/        with the Zig toolchain of PyPI's ziglang (WRIGGLE_ZIG): linux64/<NAME>.so
#                    for glibc 2.17 and later, no libstdc++ needed (libc++ linked in), and
#                    win64/<NAME>.dll; without Zig, linux64 only, by this compiler (not portable)
#   <NAME>_describe  tool that writes modelDescription.xml and documentation/ from the table
#   <NAME>.fmu       the zipped FMI 2.0 FMU in ${CMAKE_BINARY_DIR}/fmus, installed to wriggle/fmus
#   fmi3/<NAME>.fmu  the FMI 3.0 FMU of the same model (binaries/x86_64-linux and x86_64-windows;
#                    sources/buildDescription.xml), installed to wriggle/fmus/fmi3
#
# wriggle_zig_library(OUTPUT <file> PLATFORM linux64|win64 SOURCES ... [OBJECTS ...] INCLUDES ...
#                     [EXPORTS <version script>] [DEPENDS ...] COMMENT <text>)
#   one portable shared library cross-compiled by Zig: every binary this project ships. A model's
#   own sources are compiled once per platform (wriggle_zig_object) and linked into both its
#   FMI 2.0 and its FMI 3.0 binary; only the FMI layer's entry file is compiled per version.
set(WRIGGLE_COMMON_DIR ${CMAKE_CURRENT_LIST_DIR}/../fmus/common)
get_filename_component(WRIGGLE_COMMON_DIR ${WRIGGLE_COMMON_DIR} ABSOLUTE)
set(WRIGGLE_FMI2_EXPORTS ${CMAKE_CURRENT_LIST_DIR}/fmi2_exports.map)
set(WRIGGLE_FMI3_EXPORTS ${CMAKE_CURRENT_LIST_DIR}/fmi3_exports.map)
set(WRIGGLE_STAGE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/stage_sources.py)
set(WRIGGLE_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)

# The Zig toolchain (PyPI's ziglang, a build requirement) cross-compiles the shipped binaries:
# glibc 2.17 is the manylinux2014 baseline; baseline x86_64 (SSE2) like the host build, no FMA
# contraction, no errno or traps (as the host build), so every binary steps bit for bit like the
# Python module (tests/fmi/test_portable.py).
option(WRIGGLE_ZIG "build the FMUs' binaries with the Zig toolchain (portable linux64 and win64)" ON)
set(WRIGGLE_ZIG_FLAGS -std=c++17 -O3 -DNDEBUG -g0 -s -mcpu=baseline -ffp-contract=off -fno-math-errno -fno-trapping-math
    -fvisibility=hidden -fvisibility-inlines-hidden)
set(WRIGGLE_ZIG_TARGET_linux64 x86_64-linux-gnu.2.17)
set(WRIGGLE_ZIG_TARGET_win64 x86_64-windows-gnu)
set(WRIGGLE_SUFFIX_linux64 .so)
set(WRIGGLE_SUFFIX_win64 .dll)
# WRIGGLE_ZIG_EXECUTABLE: a zig to use instead of the build Python's ziglang (make passes one
# kept outside the clone, whose C++ runtimes Zig's cache then keeps across clones).
set(WRIGGLE_ZIG_EXECUTABLE "" CACHE FILEPATH "zig executable for the portable binaries (default: ${WRIGGLE_PYTHON} -m ziglang)")
if(WRIGGLE_ZIG_EXECUTABLE)
  set(WRIGGLE_ZIG_COMMAND ${WRIGGLE_ZIG_EXECUTABLE})
else()
  set(WRIGGLE_ZIG_COMMAND ${WRIGGLE_PYTHON} -m ziglang)
endif()
if(WRIGGLE_ZIG AND NOT WRIGGLE_HARNESSES)
  execute_process(COMMAND ${WRIGGLE_ZIG_COMMAND} version
                  OUTPUT_VARIABLE WRIGGLE_ZIG_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _zig_rc ERROR_QUIET)
  if(NOT _zig_rc EQUAL 0)
    message(WARNING "no zig (${WRIGGLE_ZIG_COMMAND}; pip install ziglang): the FMUs get "
                    "linux64 binaries of this compiler only, which need this machine's glibc")
    set(WRIGGLE_ZIG OFF)
  else()
    message(STATUS "FMU binaries: Zig ${WRIGGLE_ZIG_VERSION} (linux64 for glibc 2.17, win64)")
  endif()
else()
  set(WRIGGLE_ZIG OFF)
endif()

# One object compiled by Zig for a platform (wriggle_zig_object(OUTPUT <file.o> PLATFORM ...
# SOURCE <file> INCLUDES ... [DEPENDS ...])), to be linked by wriggle_zig_library's OBJECTS.
function(wriggle_zig_object)
  cmake_parse_arguments(Z "" "OUTPUT;PLATFORM;SOURCE" "INCLUDES;DEPENDS" ${ARGN})
  get_filename_component(dir ${Z_OUTPUT} DIRECTORY)
  set(flags ${WRIGGLE_ZIG_FLAGS} -c)
  if(Z_PLATFORM STREQUAL "linux64")
    list(APPEND flags -fPIC)
  endif()
  set(includes)
  foreach(inc ${Z_INCLUDES})
    list(APPEND includes -I ${inc})
  endforeach()
  get_filename_component(name ${Z_SOURCE} NAME)
  add_custom_command(
    OUTPUT ${Z_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${WRIGGLE_ZIG_COMMAND} c++ -target ${WRIGGLE_ZIG_TARGET_${Z_PLATFORM}} ${flags} ${includes}
            ${Z_SOURCE} -o ${Z_OUTPUT}
    DEPENDS ${Z_SOURCE} ${Z_DEPENDS}
    COMMENT "Compiling ${name} for ${Z_PLATFORM} with Zig")
endfunction()

function(wriggle_zig_library)
  cmake_parse_arguments(Z "" "OUTPUT;PLATFORM;EXPORTS;COMMENT" "SOURCES;OBJECTS;INCLUDES;DEPENDS" ${ARGN})
  get_filename_component(dir ${Z_OUTPUT} DIRECTORY)
  set(flags ${WRIGGLE_ZIG_FLAGS} -shared)
  set(after)
  if(Z_PLATFORM STREQUAL "linux64")
    list(APPEND flags -fPIC -Wl,--no-undefined -Wl,-Bsymbolic)
    if(Z_EXPORTS)
      list(APPEND flags -Wl,--version-script=${Z_EXPORTS})
    endif()
  else()  # no import library or debug database beside the DLL
    get_filename_component(stem ${Z_OUTPUT} NAME_WE)
    set(after COMMAND ${CMAKE_COMMAND} -E rm -f ${dir}/${stem}.lib ${dir}/${stem}.pdb)
  endif()
  set(includes)
  foreach(inc ${Z_INCLUDES})
    list(APPEND includes -I ${inc})
  endforeach()
  add_custom_command(
    OUTPUT ${Z_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${WRIGGLE_ZIG_COMMAND} c++ -target ${WRIGGLE_ZIG_TARGET_${Z_PLATFORM}} ${flags} ${includes}
            ${Z_SOURCES} ${Z_OBJECTS} -o ${Z_OUTPUT}
    ${after}
    DEPENDS ${Z_SOURCES} ${Z_OBJECTS} ${Z_DEPENDS} ${Z_EXPORTS}
    COMMENT "${Z_COMMENT}")
endfunction()

function(wriggle_read_registry path)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} json)
  string(JSON n LENGTH "${json}" fmus)
  math(EXPR last "${n} - 1")
  set(folders)
  set(includes "")
  set(classes "")
  foreach(i RANGE ${last})
    string(JSON model GET "${json}" fmus ${i} model)
    string(JSON folder GET "${json}" fmus ${i} folder)
    string(JSON class GET "${json}" fmus ${i} class)
    string(JSON header GET "${json}" fmus ${i} header)
    set_property(GLOBAL PROPERTY WRIGGLE_CLASS_${model} ${class})
    set_property(GLOBAL PROPERTY WRIGGLE_HEADER_${model} ${header})
    list(APPEND folders ${folder})
    string(APPEND includes "#include \"${header}\"\n")
    string(APPEND classes " X(${class})")
  endforeach()
  list(REMOVE_DUPLICATES folders)
  set(WRIGGLE_FMU_FOLDERS ${folders} PARENT_SCOPE)
  string(JSON ngroups ERROR_VARIABLE _no_ports LENGTH "${json}" ports)
  if(_no_ports)
    set(ngroups 0)
  endif()
  set(groups "")
  set(g 0)
  while(g LESS ngroups)
    string(JSON group MEMBER "${json}" ports ${g})
    string(JSON nports LENGTH "${json}" ports ${group})
    set(names "")
    set(p 0)
    while(p LESS nports)
      string(JSON port GET "${json}" ports ${group} ${p})
      string(APPEND names "\"${port}\", ")
      math(EXPR p "${p} + 1")
    endwhile()
    string(APPEND groups "    {\"${group}\", {${names}}},\n")
    math(EXPR g "${g} + 1")
  endwhile()
  file(CONFIGURE OUTPUT ${WRIGGLE_GENERATED_DIR}/wriggle_models.hpp @ONLY CONTENT
"// Written by the build (cmake/WriggleFmu.cmake) from fmus/registry.json: every model's header,
// WRIGGLE_MODELS(X) over their classes, and the registry's port groups. Do not edit.
#pragma once

#include <map>
#include <string>
#include <vector>

${includes}
#define WRIGGLE_MODELS(X)${classes}

namespace wriggle {
namespace registry {
inline const std::vector<std::string>& ports(const std::string& group) {
  static const std::map<std::string, std::vector<std::string>> groups = {
${groups}  };
  return groups.at(group);
}
}  // namespace registry
}  // namespace wriggle
")
endfunction()

# One FMI version's FMU of the model (called by wriggle_add_fmu, whose variables it reads):
# its sources/, binaries, model description, documentation and archive.
function(_wriggle_fmu_version V)
  if(V STREQUAL "2")
    set(stage ${CMAKE_BINARY_DIR}/fmu_stage/${FMU_NAME})
    set(archive_dir ${CMAKE_BINARY_DIR}/fmus)
    set(install_dir wriggle/fmus)
    set(dir_linux64 linux64)
    set(dir_win64 win64)
    set(exports ${WRIGGLE_FMI2_EXPORTS})
    set(lib ${FMU_NAME})
  else()  # FMI 3: the platform tuples of FMI 3.0 sec. 2.5.1.1
    set(stage ${CMAKE_BINARY_DIR}/fmu_stage/fmi3/${FMU_NAME})
    set(archive_dir ${CMAKE_BINARY_DIR}/fmus/fmi3)
    set(install_dir wriggle/fmus/fmi3)
    set(dir_linux64 x86_64-linux)
    set(dir_win64 x86_64-windows)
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
  set(staged)
  foreach(name ${src_names})
    list(APPEND staged ${stage}/sources/${name})
  endforeach()
  add_custom_command(
    OUTPUT ${stage}/sources/README.md ${staged}
    COMMAND ${WRIGGLE_PYTHON} ${WRIGGLE_STAGE_SOURCES} --out ${stage}/sources --name ${FMU_NAME}
            --compiler ${CMAKE_CXX_COMPILER} --eigen ${EIGEN3_INCLUDE_DIR} --fmi ${WRIGGLE_FMI_HEADERS} --fmi-version ${V}
            ${include_args} ${src_abs}
    DEPENDS ${src_abs} ${headers} ${WRIGGLE_STAGE_SOURCES}
    COMMENT "Staging ${FMU_NAME}'s sources (FMI ${V})")
  if(V STREQUAL "2")
    set(describe_args ${stage} ${readme} ${src_names})
  else()  # the sources are listed in sources/buildDescription.xml
    set(describe_args --fmi3 ${stage} ${readme})
  endif()
  set(binaries)
  set(binary_depends)
  if(WRIGGLE_ZIG)
    foreach(platform linux64 win64)
      # the model's sources once per platform, from the FMI 2.0 stage (the FMI 3.0 stage holds
      # the same files): the FMI 3.0 binary links the same objects
      if(V STREQUAL "2")
        set(objects)
        foreach(src ${FMU_SOURCES})
          get_filename_component(name ${src} NAME)
          set(obj ${CMAKE_BINARY_DIR}/fmu_objects/${FMU_NAME}/${platform}/${name}.o)
          wriggle_zig_object(OUTPUT ${obj} PLATFORM ${platform} SOURCE ${stage}/sources/${name}
                             INCLUDES ${stage}/sources DEPENDS ${stage}/sources/README.md)
          list(APPEND objects ${obj})
        endforeach()
        set_property(GLOBAL PROPERTY WRIGGLE_OBJECTS_${FMU_NAME}_${platform} ${objects})
      endif()
      get_property(objects GLOBAL PROPERTY WRIGGLE_OBJECTS_${FMU_NAME}_${platform})
      set(rel binaries/${dir_${platform}}/${FMU_NAME}${WRIGGLE_SUFFIX_${platform}})
      wriggle_zig_library(OUTPUT ${stage}/${rel} PLATFORM ${platform}
                          SOURCES ${stage}/sources/${FMU_NAME}_fmi${V}.cpp OBJECTS ${objects} EXPORTS ${exports}
                          INCLUDES ${stage}/sources DEPENDS ${stage}/sources/README.md
                          COMMENT "Compiling ${FMU_NAME} (FMI ${V}) for ${dir_${platform}} with Zig")
      list(APPEND binaries ${rel})
      list(APPEND binary_depends ${stage}/${rel})
    endforeach()
  else()  # this compiler's, for this machine
    list(APPEND binaries binaries/${dir_linux64}/${FMU_NAME}.so)
    add_library(${lib} SHARED ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi${V}.cpp)
    target_include_directories(${lib} PRIVATE ${WRIGGLE_FMI_HEADERS})
    target_link_libraries(${lib} PRIVATE ${FMU_NAME}_model)
    # Self-contained binary: no unresolved symbols, the C++ runtime linked in, and calls
    # inside the library bound to the library's own definitions.
    target_link_options(${lib} PRIVATE -Wl,--no-undefined -Wl,-Bsymbolic -static-libstdc++ -static-libgcc
                        -Wl,--version-script=${exports})
    set_property(TARGET ${lib} APPEND PROPERTY LINK_DEPENDS ${exports})
    set_target_properties(${lib} PROPERTIES OUTPUT_NAME ${FMU_NAME} PREFIX ""
                          LIBRARY_OUTPUT_DIRECTORY ${stage}/binaries/${dir_linux64})
    set(binary_depends ${lib})
  endif()

  # documentation/README.md is the README without its source-tree notes (the describe tool
  # drops what lies between <!-- BEGIN source-tree --> and <!-- END source-tree -->), so that
  # the FMU's documentation names no file the FMU does not carry; DOCS files go beside it
  set(doc_outputs)
  set(doc_copies)
  set(doc_members)
  set(doc_depends)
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
  cmake_parse_arguments(FMU "" "NAME;README" "SOURCES;INCLUDES;DOCS" ${ARGN})
  foreach(arg NAME README SOURCES)
    if(NOT FMU_${arg})
      message(FATAL_ERROR "wriggle_add_fmu: ${arg} is required")
    endif()
  endforeach()
  get_property(FMU_CLASS GLOBAL PROPERTY WRIGGLE_CLASS_${FMU_NAME})
  get_property(FMU_HEADER GLOBAL PROPERTY WRIGGLE_HEADER_${FMU_NAME})
  if(NOT FMU_CLASS)
    message(FATAL_ERROR "wriggle_add_fmu: ${FMU_NAME} has no entry in fmus/registry.json (docs/adding-an-fmu.md)")
  endif()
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

  if(WRIGGLE_HARNESSES)  # the FMU's entry points with a deterministic call-sequence fuzzer, per version
    foreach(fuzz fuzz fuzz_fmi3)
      configure_file(${WRIGGLE_COMMON_DIR}/${fuzz}_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${fuzz}_${FMU_NAME}.cpp @ONLY)
      add_executable(${fuzz}_${FMU_NAME} ${CMAKE_CURRENT_BINARY_DIR}/${fuzz}_${FMU_NAME}.cpp)
      target_include_directories(${fuzz}_${FMU_NAME} PRIVATE ${WRIGGLE_FMI_HEADERS})
      target_link_libraries(${fuzz}_${FMU_NAME} PRIVATE ${FMU_NAME}_model)
      set_target_properties(${fuzz}_${FMU_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
    endforeach()
  endif()
endfunction()
