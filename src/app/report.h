// What a headless run writes: the telemetry CSV and the end-of-run summary.
#pragma once

#include <stdio.h>

#include "core/sim.h"
#include "nn/load.h"

// context the summary shows besides the Sim
typedef struct {
    const char *config;      // config file
    const char *scenario;    // scenario file ("" for none)
    const char *name;        // scenario.name
    const char *description; // scenario.description
    double wall;             // wall time of the run [s]
    const char *model;       // the network file ("" or NULL for none)
    const NnFileInfo *nn;    // what it was (NULL for none)
} ReportInfo;

// the CSV header: t, the ten states, Q, the five inputs, the references, then extras, then
// nn_0 .. nn_{m-1} when sim has a network
void report_csv_header(FILE *f, const Sim *sim);

// one row: the state at t, the input applied over [t, t+dt) and the tension of both (%.17g)
void report_csv_row(FILE *f, const Sim *sim);

// every event in the log, one CSV row each: kind,severity,start,end,peak,unit
void report_events_csv(FILE *f, const Sim *sim);

// the end-of-run summary as text or as one JSON object
void report_summary_text(FILE *f, const Sim *sim, const ReportInfo *info);
void report_summary_json(FILE *f, const Sim *sim, const ReportInfo *info);
