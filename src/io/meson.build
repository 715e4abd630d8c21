# outputs: temporary file and rename, or in place; the registry a signal handler sweeps; JSON
# numbers and YAML quoted scalars as the project's files write them; the reach.csv enclosure
# format verify writes and render --reach reads.
# libc (and libm) only.
io_lib = static_library('qtio',
  'outfile.c', 'json.c', 'yamlq.c', 'reach.c',
  include_directories: inc,
  dependencies: [m_dep],
)
io_dep = declare_dependency(link_with: io_lib, include_directories: inc, dependencies: [m_dep])
