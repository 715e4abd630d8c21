# safety assurance: distributions and seeded sampling, one flight judged by the rules, the
# statistics, runs.csv, the threads of a campaign
assure_src = ['assure.c', 'stats.c', 'campaign.c']
assure_deps = [config_dep, thread_dep, m_dep]
assure_lib = static_library('qtassure', assure_src,
  include_directories: inc,
  c_args: core_opt,
  dependencies: assure_deps,
)
assure_dep = declare_dependency(link_with: assure_lib, dependencies: assure_deps)
