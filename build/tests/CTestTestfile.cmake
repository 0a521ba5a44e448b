# CMake generated Testfile for 
# Source directory: /work/main/tests
# Build directory: /work/main/build/tests
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
include("/work/main/build/tests/hc_unit_tests[1]_include.cmake")
include("/work/main/build/tests/hc_alloc_tests[1]_include.cmake")
add_test([=[integration.test_config_errors]=] "bash" "/work/main/tests/integration/test_config_errors.sh")
set_tests_properties([=[integration.test_config_errors]=] PROPERTIES  ENVIRONMENT "HEADCOUNT=/work/main/build/headcount;HC_SOURCE_DIR=/work/main;HC_BUILD_DIR=/work/main/build" LABELS "integration" SKIP_RETURN_CODE "77" TIMEOUT "600" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;28;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[integration.test_run_lifecycle]=] "bash" "/work/main/tests/integration/test_run_lifecycle.sh")
set_tests_properties([=[integration.test_run_lifecycle]=] PROPERTIES  ENVIRONMENT "HEADCOUNT=/work/main/build/headcount;HC_SOURCE_DIR=/work/main;HC_BUILD_DIR=/work/main/build" LABELS "integration" SKIP_RETURN_CODE "77" TIMEOUT "600" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;28;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lint.firmware_includes]=] "bash" "/work/main/ci/check_firmware_includes.sh")
set_tests_properties([=[lint.firmware_includes]=] PROPERTIES  LABELS "unit;lint" WORKING_DIRECTORY "/work/main" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;34;add_test;/work/main/tests/CMakeLists.txt;0;")
subdirs("bench")
