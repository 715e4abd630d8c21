# the headless renderer: the only includer of OSMesa, GL and <png.h>. It draws snapshots with
# a SceneDesc the app fills from the config (src/app/scenecfg.c); it sees neither the Sim nor
# the config module
render_lib = static_library('qtrender',
  'gl_osmesa.c', 'gl_api.c', 'gfx.c',
  'batch.c', 'font.c', 'labels.c', 'cover.c', 'scene.c', 'renderer.c',
  'pngio.c', 'encoder.c', 'frames.c', 'video.c', 'recorder.c', 'datadir.c',
  include_directories: inc,
  c_args: [
    '-DQT_DATA_DIR="' + datadir + '"',
    '-DQT_SOURCE_DIR="' + meson.project_source_root() + '"',
    '-DQT_BUILD_DIR="' + meson.project_build_root() + '"',
  ],
  dependencies: [snap_dep, io_dep, osmesa_dep, png_dep, thread_dep, m_dep],
)
# users link OSMesa and libpng but do not see their headers
render_dep = declare_dependency(link_with: render_lib,
  dependencies: [snap_dep, io_dep, thread_dep, m_dep,
                 osmesa_dep.partial_dependency(links: true),
                 png_dep.partial_dependency(links: true)])

install_data('../../shaders/scene.vert.glsl', '../../shaders/scene.frag.glsl',
  install_dir: datadir / 'shaders')
install_data('../../assets/font_sdf.png', '../../assets/font_sdf.txt',
  '../../assets/LICENSE-DejaVu.txt',
  install_dir: datadir / 'assets')
