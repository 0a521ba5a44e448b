# drivers — implementations of the HAL on Linux APIs and libraries, plus null and fake backends.
# Every subfolder's .cpp files go into one library; the board's configuration picks at run time.
file(GLOB_RECURSE HC_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hc_drivers STATIC ${HC_DRIVER_SOURCES})
target_include_directories(hc_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_drivers PUBLIC hc_hal hc_firmware PkgConfig::MODBUS PkgConfig::GPIOD PkgConfig::DC1394
                      PkgConfig::USB PNG::PNG hc::opencv_core hc::opencv_imgproc Threads::Threads)
