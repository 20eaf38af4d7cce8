# mojo_model: the MOJO networks in LibTorch (depends on mojo_engine; never on GL or ImGui).
file(GLOB MOJO_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mojo_model STATIC ${MOJO_MODEL_SOURCES})
target_include_directories(mojo_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mojo_model PUBLIC mojo_engine ${TORCH_LIBRARIES} PRIVATE mojo_warnings)
target_compile_options(mojo_model PRIVATE -Wno-pedantic)
# The decoder kernel is Eigen-only and has no Eigen type in its header (decoder_kernel.h), so it
# may be compiled for another instruction set than the rest.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/decoder_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "${MOJO_KERNEL_FLAGS}")
