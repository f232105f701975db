# wriggle_add_fmu(NAME <modelIdentifier> CLASS <C++ class> HEADER <header> README <file>
#                 SOURCES <model sources...> [INCLUDES <extra include folders...>]
#                 [DOCS <more documentation files the README refers to...>])
#
# From one model class and its variable table, builds:
#   <NAME>_model     static library of the physics (also linked into the Python module)
#   <NAME>           binaries/linux64/<NAME>.so with the fmi2* entry points (fmus/common)
#   <NAME>_describe  tool that writes modelDescription.xml and documentation/ from the table
#   <NAME>.fmu       the zipped FMU in ${CMAKE_BINARY_DIR}/fmus, installed to wriggle/fmus
set(WRIGGLE_COMMON_DIR ${CMAKE_CURRENT_LIST_DIR}/../fmus/common)
get_filename_component(WRIGGLE_COMMON_DIR ${WRIGGLE_COMMON_DIR} ABSOLUTE)
set(WRIGGLE_FMI2_EXPORTS ${CMAKE_CURRENT_LIST_DIR}/fmi2_exports.map)

function(wriggle_add_fmu)
  cmake_parse_arguments(FMU "" "NAME;CLASS;HEADER;README" "SOURCES;INCLUDES;DOCS" ${ARGN})
  foreach(arg NAME CLASS HEADER README SOURCES)
    if(NOT FMU_${arg})
      message(FATAL_ERROR "wriggle_add_fmu: ${arg} is required")
    endif()
  endforeach()
  set(stage ${CMAKE_BINARY_DIR}/fmu_stage/${FMU_NAME})
  set(archive ${CMAKE_BINARY_DIR}/fmus/${FMU_NAME}.fmu)
  get_filename_component(readme ${FMU_README} ABSOLUTE)

  add_library(${FMU_NAME}_model STATIC ${FMU_SOURCES})
  target_include_directories(${FMU_NAME}_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${WRIGGLE_COMMON_DIR} ${FMU_INCLUDES})
  target_link_libraries(${FMU_NAME}_model PUBLIC Eigen3::Eigen)
  set_property(GLOBAL APPEND PROPERTY WRIGGLE_MODEL_LIBS ${FMU_NAME}_model)

  configure_file(${WRIGGLE_COMMON_DIR}/fmi2_entry.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi2.cpp @ONLY)
  add_library(${FMU_NAME} SHARED ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_fmi2.cpp)
  target_include_directories(${FMU_NAME} PRIVATE ${WRIGGLE_FMI2_HEADERS})
  target_link_libraries(${FMU_NAME} PRIVATE ${FMU_NAME}_model)
  # Self-contained binary: no unresolved symbols, the C++ runtime linked in, and calls
  # inside the library bound to the library's own definitions.
  target_link_options(${FMU_NAME} PRIVATE -Wl,--no-undefined -Wl,-Bsymbolic -static-libstdc++ -static-libgcc
                      -Wl,--version-script=${WRIGGLE_FMI2_EXPORTS})
  set_property(TARGET ${FMU_NAME} APPEND PROPERTY LINK_DEPENDS ${WRIGGLE_FMI2_EXPORTS})
  set_target_properties(${FMU_NAME} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${stage}/binaries/linux64)

  configure_file(${WRIGGLE_COMMON_DIR}/describe_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_describe.cpp @ONLY)
  add_executable(${FMU_NAME}_describe ${CMAKE_CURRENT_BINARY_DIR}/${FMU_NAME}_describe.cpp)
  target_link_libraries(${FMU_NAME}_describe PRIVATE ${FMU_NAME}_model)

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
    COMMAND ${FMU_NAME}_describe ${stage} ${readme}
    ${doc_copies}
    DEPENDS ${FMU_NAME}_describe ${readme} ${doc_depends}
    COMMENT "Describing ${FMU_NAME} from its variable table")
  add_custom_command(
    OUTPUT ${archive}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/fmus
    COMMAND ${CMAKE_COMMAND} -E rm -f ${archive}
    COMMAND ${CMAKE_COMMAND} -E tar cf ${archive} --format=zip
            modelDescription.xml binaries/linux64/${FMU_NAME}.so documentation/index.html documentation/README.md
            ${doc_members}
    WORKING_DIRECTORY ${stage}
    DEPENDS ${FMU_NAME} ${stage}/modelDescription.xml ${stage}/documentation/index.html
            ${stage}/documentation/README.md ${doc_outputs}
    COMMENT "Packing ${FMU_NAME}.fmu")
  add_custom_target(${FMU_NAME}_fmu ALL DEPENDS ${archive})
  install(FILES ${archive} DESTINATION wriggle/fmus)

  if(WRIGGLE_HARNESSES)  # the FMU's entry points with a deterministic call-sequence fuzzer
    configure_file(${WRIGGLE_COMMON_DIR}/fuzz_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${FMU_NAME}.cpp @ONLY)
    add_executable(fuzz_${FMU_NAME} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${FMU_NAME}.cpp)
    target_include_directories(fuzz_${FMU_NAME} PRIVATE ${WRIGGLE_FMI2_HEADERS})
    target_link_libraries(fuzz_${FMU_NAME} PRIVATE ${FMU_NAME}_model)
    set_target_properties(fuzz_${FMU_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/sanitize)
  endif()
endfunction()
