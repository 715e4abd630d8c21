# outputs: temporary file and rename, or in place; the registry a signal handler sweeps; JSON
# numbers and YAML quoted scalars as the project's files write them.
# libc only.
io_lib = static_library('qtio',
  'outfile.c', 'json.c', 'yamlq.c',
  include_directories: inc,
)
io_dep = declare_dependency(link_with: io_lib, include_directories: inc)
