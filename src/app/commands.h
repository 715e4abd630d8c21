// The subcommands of quadtether; each takes the arguments after its name and returns the
// process exit status (0 success, 1 runtime failure, 2 usage or config error).
#pragma once

int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);

// draw the scenario into PNG frames or a video (built when the render feature is on)
int cmd_render(int argc, char **argv);
