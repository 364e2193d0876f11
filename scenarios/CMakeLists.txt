# scenarios: the top floor, the composition root. It alone knows every concrete type. Its
# rooms are one CMake library each, and each room's DEPS list is its layering contract
# (cmake/CheckLayering.cmake enforces the same lists on the includes; docs/ARCHITECTURE.md):
#   config <- tasks <- world <- server <- bench <- cli
# config: the scenario reader, key tables and validation (des, radio, mission only);
# tasks: the spectrum and search learning tasks over the model; world: the assembly of one
# episode, its recorder and the learned policies; server: `cosearch serve`; bench: every
# benchmark; cli: main, the command line and one file per command.
# The scenario files (*.ini) and regression/ stay at the top of this folder.
add_subdirectory(config)
add_subdirectory(tasks)
add_subdirectory(world)
add_subdirectory(server)
add_subdirectory(bench)
add_subdirectory(cli)
