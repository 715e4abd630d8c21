# safety assurance: distributions and seeded sampling, one flight judged by the rules, the
# statistics, runs.csv, the threads of a campaign; the falsification search when NLopt is here
nlopt_dep = dependency('nlopt', required: get_option('nlopt'))
have_nlopt = nlopt_dep.found()
assure_src = ['assure.c', 'stats.c', 'campaign.c']
assure_deps = [config_dep, thread_dep, m_dep]
if have_nlopt
  assure_src += 'falsify.c'
  assure_deps += nlopt_dep
endif
assure_lib = static_library('qtassure', assure_src,
  include_directories: inc,
  c_args: core_opt,
  dependencies: assure_deps,
)
assure_dep = declare_dependency(link_with: assure_lib, dependencies: assure_deps)
