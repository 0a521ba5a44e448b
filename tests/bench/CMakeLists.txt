# tests/bench — `make bench`: speed figures as ratios against peers measured in the same run.
# Each tests/bench/bench_NAME.cpp is its own executable hc_bench_NAME (ci/bench.sh runs them all).
# OpenCV calib3d (StereoBM/SGBM), video (MOG2) and imgcodecs are linked here only, never into the firmware.
hc_find_opencv_module(calib3d FALSE)
hc_find_opencv_module(video FALSE)
hc_find_opencv_module(imgcodecs FALSE)
file(GLOB HC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(HC_OPENCV_calib3d_FOUND AND HC_OPENCV_video_FOUND AND HC_OPENCV_imgcodecs_FOUND)
  foreach(src ${HC_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(hc_${name} ${src})
    target_include_directories(hc_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(hc_${name} PRIVATE hc_app hc::opencv_calib3d hc::opencv_video hc::opencv_imgcodecs)
    target_compile_definitions(hc_${name} PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               HC_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
  endforeach()
else()
  message(STATUS "benchmarks skipped: OpenCV calib3d/video/imgcodecs not found")
endif()
