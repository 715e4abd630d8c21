if have_render
  subdir('render')
endif
