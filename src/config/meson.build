# config.yaml and the open-loop CSV: the only includer of <yaml.h>; the network file through
# the nn loader when this build has one
config_deps = [core_dep, io_dep, yaml_dep]
# where scenario names are looked for after the config's own folder (cfg_data_dirs)
config_args = [
  '-DQT_DATA_DIR="' + datadir + '"',
  '-DQT_SOURCE_DIR="' + meson.project_source_root() + '"',
]
if is_variable('nn_load_dep')
  config_deps += nn_load_dep
  config_args += '-DQT_HAVE_NN=1'
endif
config_lib = static_library('qtconfig',
  'config.c', 'inputs.c', 'util.c', 'vary.c',
  include_directories: inc,
  c_args: config_args,
  dependencies: config_deps,
)
config_dep = declare_dependency(link_with: config_lib, dependencies: config_deps)
