// The subcommands of quadtether; each takes the arguments after its name and returns the
// process exit status (0 success, 1 runtime failure, 2 usage or config error).
#pragma once

#include <signal.h>

int cmd_run(int argc, char **argv);
int cmd_bench(int argc, char **argv);

// the live dashboard; stop is the signal flag of main.c: the dashboard ends when it is set
int cmd_live(int argc, char **argv, volatile sig_atomic_t *stop);

// draw the scenario into PNG frames or a video (built when the render feature is on)
int cmd_render(int argc, char **argv);

// Monte Carlo campaigns over sampled parameters, and merge of their shards
int cmd_campaign(int argc, char **argv);

// search the box of varied parameters for a flight that breaks a rule (built with NLopt)
int cmd_falsify(int argc, char **argv);

// prove a one-step property of the configured network over a box of inputs, or falsify it
int cmd_verify_net(int argc, char **argv);
int cmd_verify(int argc, char **argv);

// write the problem the config flies in the formats other verification tools read
int cmd_export(int argc, char **argv);
