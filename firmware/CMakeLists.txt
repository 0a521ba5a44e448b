# firmware — the pure per-frame vision core. Sees only the C++ standard library, Eigen and the
# board's constexpr profile (never hal/, drivers/, app/ or the OS: ci/check_firmware_includes.sh).
file(GLOB_RECURSE HC_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hc_firmware STATIC ${HC_FIRMWARE_SOURCES})
target_include_directories(hc_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${HC_BOARD_DIR}/include)
target_link_libraries(hc_firmware PUBLIC Eigen3::Eigen)
target_compile_options(hc_firmware PRIVATE -fno-exceptions)
