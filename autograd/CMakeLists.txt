# autograd/: the reverse-mode engine and its ops. Depends on core only (never Bullet/PCL/OpenCV).
file(GLOB NERP_AUTOGRAD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_autograd STATIC ${NERP_AUTOGRAD_SOURCES})
target_link_libraries(nerp_autograd PUBLIC nerp_core)
