# config.yaml and the open-loop CSV: the only includer of <yaml.h>
config_lib = static_library('qtconfig',
  'config.c', 'inputs.c', 'util.c',
  include_directories: inc,
  dependencies: [core_dep, yaml_dep],
)
config_dep = declare_dependency(link_with: config_lib, dependencies: core_dep)
