# Programs: the `mojo` command line (cli/); the Studio and the renderer (studio/, render/) need the
# GL stack and are added when their sources exist.
add_subdirectory(cli)
