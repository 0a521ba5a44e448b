# tests/bench — `make bench`: speed figures as ratios against peers measured in the same run.
# OpenCV calib3d (StereoBM/SGBM), video (MOG2) and imgcodecs are linked here only, never into the firmware.
hc_find_opencv_module(calib3d FALSE)
hc_find_opencv_module(video FALSE)
hc_find_opencv_module(imgcodecs FALSE)
file(GLOB HC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HC_BENCH_SOURCES AND HC_OPENCV_calib3d_FOUND AND HC_OPENCV_video_FOUND AND HC_OPENCV_imgcodecs_FOUND)
  add_executable(hc_bench ${HC_BENCH_SOURCES})
  target_link_libraries(hc_bench PRIVATE hc_app hc::opencv_calib3d hc::opencv_video hc::opencv_imgcodecs)
  target_compile_definitions(hc_bench PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             HC_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
endif()
