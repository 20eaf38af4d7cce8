# Programs: the `mojo` command line (cli/); the renderer (render/) and the Studio (studio/) need
# the GL stack (GLFW, OSMesa, Dear ImGui, GLM, OpenImageIO) and are built when it was found.
if(MOJO_HAVE_GL)
  add_subdirectory(render)
  if(MOJO_BUILD_MODEL)
    add_subdirectory(studio)
  endif()
endif()
add_subdirectory(cli)
