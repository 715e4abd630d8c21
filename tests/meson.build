if ncurses_dep.found()
  subdir('dash')
endif
