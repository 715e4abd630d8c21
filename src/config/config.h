// config.yaml: the schema, strict loading with libyaml, --set overrides, saving gains in place.
// Every error is one line "FILE:LINE:COL: key.path: what is wrong" written into the caller's
// buffer; nothing here prints or exits.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "core/sim.h"
#include "nn/load.h"
#include "settings.h"
#include "vary.h"

#define CFG_KEYS_MAX  192
#define CFG_STEPS_MAX 1e12 // most steps of sim.dt in sim.duration (and in sim.control_dt)
#define CFG_FILES_MAX 9    // the config file and up to 8 scenario files laid over it

// the weights of the environments' default reward (src/api, python/quadtether): env.reward.*
typedef enum {
    CFG_REWARD_X,      // squared x error [1/m^2]
    CFG_REWARD_Z,      // squared z error [1/m^2]
    CFG_REWARD_L,      // squared rope length error [1/m^2]
    CFG_REWARD_PHI,    // squared swing angle [1/rad^2]
    CFG_REWARD_EFFORT, // squared raw network outputs y
    CFG_REWARD_COUNT
} CfgReward;

typedef enum { CFG_SRC_DEFAULT, CFG_SRC_FILE, CFG_SRC_SET } CfgSource;

// where a value came from, for messages about it
typedef struct {
    CfgSource src;
    int file;           // index into Config.files: 0 the config file, 1.. each scenario file
    int line, col;      // 1-based position in the file (CFG_SRC_FILE)
    const char *assign; // the --set argument (CFG_SRC_SET); points into the caller's string
} CfgOrigin;

typedef struct {
    SimDef sim; // the run, safety limits in sim.safety; sim.rows points at rows below
    RenderSettings render;
    DashSettings dash;
    double reward[CFG_REWARD_COUNT];  // env.reward.*
    char path[CFG_PATH_MAX];          // the config file ("" before cfg_load)
    char scenario_path[CFG_PATH_MAX]; // the last scenario file laid over it ("" for none)
    char scenario_name[64];           // scenario.name
    char scenario_text[256];          // scenario.description
    int campaign_runs;                // campaign.runs (0: none given)
    uint64_t campaign_seed;           // campaign.seed (sim.seed unless given)
    char campaign_vary[VARY_MAX][VARY_TEXT_MAX]; // campaign.vary: a list of KEY=DIST
    int campaign_nvary;                          // items of campaign.vary
    char inputs[CFG_PATH_MAX];                   // controller.inputs as written
    char inputs_path[CFG_PATH_MAX];   // file actually read; set it before cfg_finish to override
    InputRow *rows;                   // open-loop commands, owned
    char nn_model[CFG_PATH_MAX];      // controller.nn.model as written
    char nn_model_path[CFG_PATH_MAX]; // the network file actually read
    int nn_count[4];    // values given for input_offset, input_scale, output_offset, output_scale
    Net *net;           // the network sim.nn flies, owned (NULL: none)
    NnFileInfo nn_info; // what its file was (format, SHA-256)
    CfgOrigin origin[CFG_KEYS_MAX];          // per schema key
    char files[CFG_FILES_MAX][CFG_PATH_MAX]; // files read: the config, then each scenario
    int nfiles;
} Config;

// the bytes of one file exactly as the loader parsed them
typedef struct {
    char path[CFG_PATH_MAX]; // as the loader was given it (Config.files)
    char *text;              // owned, NUL-terminated
    size_t len;
} CfgText;

// what a load read, in load order: the config file, then each scenario file. Kept apart from
// the Config (which is copied by value freely) and owned by whoever passed it to the loader:
// start it zeroed, free it with cfg_sources_free, whether the load succeeded or not.
typedef struct {
    CfgText file[CFG_FILES_MAX];
    int n;
} CfgSources;

// free what src owns and zero it
void cfg_sources_free(CfgSources *src);

// the built-in defaults (equal to the shipped config.yaml's physics); owns nothing yet.
void cfg_defaults(Config *cfg);

// read path over the values already in cfg. Returns 0, or -1 with the error in err.
int cfg_load(Config *cfg, const char *path, char *err, size_t errsz);

// read a scenario file over cfg (after cfg_load): any keys of the config, usually a
// scenario: section with the schedule plus what the scenario changes. May be called again
// for further scenario files (up to CFG_FILES_MAX - 1), each over the one before.
int cfg_load_scenario(Config *cfg, const char *path, char *err, size_t errsz);

// cfg_load (scenario false) or cfg_load_scenario (true), and when keep is not NULL and the file
// loaded, its bytes as parsed appended to keep (so a session embeds what was flown, not what
// the file holds a moment later; a config file starts keep afresh, as it starts cfg->files).
// Returns 0, or -1 with err (keep then holds the files loaded before).
int cfg_load_keep(Config *cfg, const char *path, bool scenario, CfgSources *keep, char *err,
                  size_t errsz);

// the same as cfg_load (scenario false) or cfg_load_scenario (true) from text already in memory,
// read as if it were the file at path (a session's embedded config: relative paths in it are
// relative to path's folder)
int cfg_load_text(Config *cfg, const char *path, bool scenario, const char *text, size_t len,
                  char *err, size_t errsz);

// the data folders a scenario name is looked for in after the config's own folder, in order:
// $QUADTETHER_DATA (when set), the installed data, the source tree; into dirs, NULL-terminated
void cfg_data_dirs(const char *dirs[4]);

// the scenario file for name: name itself when it holds a '/' or ends in .yaml, else
// name.yaml in the scenarios/ folder beside the config file, then in each of dirs
// (NULL-terminated; the data directories). Returns 0 with the path in out, or -1 with err.
int cfg_find_scenario(const Config *cfg, const char *name, const char *const *dirs, char *out,
                      size_t outsz, char *err, size_t errsz);

// apply one "key.path=value" with the same checks as the file. The value is YAML, as after
// "key: " in a file: a scalar, a flow list ([a, b]) or a flow mapping ({t: 1, x: 2}).
// key.path may name a list item as messages do: LIST[N] replaces item N (N = the count adds
// one at the end), LIST[N].key replaces one key of it. assign must outlive cfg.
int cfg_set(Config *cfg, const char *assign, char *err, size_t errsz);

// true when key path has a value from a file or --set (not its default)
bool cfg_key_given(const Config *cfg, const char *path);

// where key path got its value, for a message about it: "FILE:LINE:COL: path", "--set ARG:
// path" or "FILE: path (built-in default)"
void cfg_key_where(const Config *cfg, const char *path, char *buf, size_t n);

// true when path names a number of the schema: a number key, or LIST[N].name naming a number
// of a list item (disturbances.gusts[0].x); whether item N exists is for cfg_set to say
bool cfg_key_numeric(const char *path);

// apply one "key.path=value" whose value is taken literally as a plain scalar (not parsed as
// YAML): for values a program fills in, such as a folder named by an option.
int cfg_set_plain(Config *cfg, const char *assign, char *err, size_t errsz);

// fill derived defaults (initial.l from reference.l), check the keys against each other and
// load the open-loop CSV and the network (controller.inputs and controller.nn.model relative
// to the folder of the file that set them, or to the working folder when --set gave them). Call
// once, after cfg_load and the cfg_set calls.
int cfg_finish(Config *cfg, char *err, size_t errsz);

// check controller.nn's wiring (inputs, outputs, their offsets and scales, the period) and
// fill the offsets and scales not given, without loading a network: cfg_finish does this for a
// network it loads; an environment whose policy lives outside calls it after cfg_finish.
int cfg_nn_wiring(Config *cfg, char *err, size_t errsz);

// write the effective config of cfg (after cfg_finish) to f as one self-contained YAML file:
// every key of the schema with the value the run uses, lists in full, paths absolute, the
// seed; loaded alone over the defaults it gives the same run. Returns 0, or -1 with err.
int cfg_write_effective(const Config *cfg, FILE *f, char *err, size_t errsz);

// the same text in a new buffer *text of *len bytes, NUL-terminated (free() it).
int cfg_effective_text(const Config *cfg, char **text, size_t *len, char *err, size_t errsz);

// free what cfg owns.
void cfg_fini(Config *cfg);

// write gains into the config file at path: only the kp, ki, kd scalars of
// controller.pid.<loop> change, every other byte stays. Through a temporary file and a rename.
int cfg_save_gains(const char *path, const PidGains gains[LOOP_COUNT], char *err, size_t errsz);
