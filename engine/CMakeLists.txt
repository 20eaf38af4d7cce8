# mojo_engine: file formats, motion, bodies, fitting, metrics, export. No GL, no LibTorch.
file(GLOB MOJO_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/util/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/motion/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/body/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/export/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/dataset/*.cpp)
add_library(mojo_engine STATIC ${MOJO_ENGINE_SOURCES})
target_include_directories(mojo_engine PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_compile_definitions(mojo_engine PRIVATE MOJO_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(mojo_engine PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF mojo_warnings)
