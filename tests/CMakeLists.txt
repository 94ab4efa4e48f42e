# One GoogleTest executable per module: tests/<module>/*.cpp -> test_<module>.
# Tests find their fixtures through NERP_TEST_DATA (tests/fixtures).
find_package(GTest REQUIRED)
include(GoogleTest)

function(nerp_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest_main)
  # Shared helpers as "support/<file>.h" (tests/support/).
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # As for the nerp executable (tools/CMakeLists.txt): an Eigen function a test instantiates out
  # of line (aligned_malloc under -march=native) must not be exported, or libpcl binds to it.
  target_compile_options(test_${module} PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden)
  target_compile_definitions(test_${module} PRIVATE
    NERP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
    NERP_BINARY_DIR="${CMAKE_BINARY_DIR}"
    NERP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(module core autograd nn train sim graph plan)
  if(TARGET nerp_${module})
    nerp_module_tests(${module} nerp_${module})
  endif()
endforeach()
# The cloud-frame tests write PCD's binary_compressed data themselves.
if(TARGET test_plan)
  find_package(liblzf REQUIRED)
  target_link_libraries(test_plan PRIVATE liblzf::liblzf)
endif()
# End-to-end runs of the nerp executable.
file(GLOB NERP_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${NERP_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:nerp>)
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 600)
endforeach()
# Fuzz targets, replaying their seed corpus (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)
