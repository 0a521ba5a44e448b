# app — wiring, main loop, configuration, commands: the only place firmware, hal and drivers meet.
file(GLOB_RECURSE HC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM HC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(hc_app STATIC ${HC_APP_SOURCES})
target_include_directories(hc_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_app PUBLIC hc_firmware hc_hal hc_drivers Threads::Threads)

add_executable(headcount main.cpp)
target_link_libraries(headcount PRIVATE hc_app)
set_target_properties(headcount PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
