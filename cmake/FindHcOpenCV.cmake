# cmake/FindHcOpenCV.cmake — finds OpenCV module libraries one by one (Debian's per-module -dev
# packages ship no OpenCVConfig.cmake). Defines imported targets hc::opencv_<module>.
find_path(HC_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
function(hc_find_opencv_module module required)
  find_library(HC_OPENCV_${module}_LIBRARY opencv_${module})
  if(HC_OPENCV_${module}_LIBRARY AND HC_OPENCV_INCLUDE_DIR)
    add_library(hc::opencv_${module} UNKNOWN IMPORTED)
    set_target_properties(hc::opencv_${module} PROPERTIES IMPORTED_LOCATION ${HC_OPENCV_${module}_LIBRARY}
                          INTERFACE_INCLUDE_DIRECTORIES ${HC_OPENCV_INCLUDE_DIR})
    set(HC_OPENCV_${module}_FOUND TRUE PARENT_SCOPE)
  elseif(required)
    message(FATAL_ERROR "OpenCV module ${module} not found (Debian package libopencv-${module}-dev)")
  endif()
endfunction()
