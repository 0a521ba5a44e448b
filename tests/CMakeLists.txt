# tests — unit tests (gtest, one binary, every tests/unit/**/*_test.cpp), the no-allocation proof,
# integration tests with real peers (tests/integration/test_*.sh|py) and the benchmark.
include(GoogleTest)

file(GLOB_RECURSE HC_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(hc_unit_tests ${HC_UNIT_SOURCES})
target_include_directories(hc_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_unit_tests PRIVATE hc_app GTest::gtest_main)
target_compile_definitions(hc_unit_tests PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           HC_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
gtest_discover_tests(hc_unit_tests PROPERTIES LABELS unit TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" DISCOVERY_TIMEOUT 60)

# The no-allocation proof: malloc/new interposed in this binary only.
file(GLOB HC_ALLOC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/alloc/*.cpp)
add_executable(hc_alloc_tests ${HC_ALLOC_SOURCES})
target_link_libraries(hc_alloc_tests PRIVATE hc_app GTest::gtest)
target_compile_definitions(hc_alloc_tests PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(hc_alloc_tests PROPERTIES LABELS "unit;alloc" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" DISCOVERY_TIMEOUT 60)

# Integration tests: scripts run against the built binary; exit 77 = skipped (reported as SKIP).
file(GLOB HC_INTEGRATION_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.sh
     ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.py)
foreach(script ${HC_INTEGRATION_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  if(script MATCHES "\\.py$")
    add_test(NAME integration.${name} COMMAND /usr/bin/python3 ${script})
  else()
    add_test(NAME integration.${name} COMMAND bash ${script})
  endif()
  set_tests_properties(integration.${name} PROPERTIES LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "HEADCOUNT=$<TARGET_FILE:headcount>;HC_SOURCE_DIR=${CMAKE_SOURCE_DIR};HC_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()

add_test(NAME lint.firmware_includes COMMAND bash ${CMAKE_SOURCE_DIR}/ci/check_firmware_includes.sh
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(lint.firmware_includes PROPERTIES LABELS "unit;lint")

# Tests make scratch files only through the helpers that remove them (tests/support/temp_dir.hpp & co.).
add_test(NAME lint.tests_temp_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_temp_files.sh
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(lint.tests_temp_files PROPERTIES LABELS "unit;lint")

if(HC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
