# hal — interfaces and plain data types only: a header-only interface library.
add_library(hc_hal INTERFACE)
target_include_directories(hc_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
