// The registered controllers: each is a row of {ops, set-up from a SimDef}, and its
// data has a place in CtrlStore. A new controller is its own file plus one row here (its
// ControllerType, its member of CtrlStore, its row and name in ctrlreg.c).
#pragma once

#include "control.h"
#include "nnctrl.h"

struct SimDef;

// the controllers controller.type names, in the order of ctrl_kinds
typedef enum { CTRL_PID, CTRL_OPEN_LOOP, CTRL_NN, CTRL_TYPE_COUNT } ControllerType;

// room for the data of any registered controller
typedef union {
    Cascade cascade;
    OpenLoop openloop;
    NnCtrl nn;
} CtrlStore;

// one registered controller
typedef struct {
    const ControllerOps *ops; // what it does (ops->name as controller.type spells it)
    // set up its data in self (a CtrlStore) from def; def's tables must outlive it
    void (*init)(void *self, const struct SimDef *def);
} CtrlKind;

extern const CtrlKind ctrl_kinds[CTRL_TYPE_COUNT];

// the names of ctrl_kinds, in order, NULL-terminated (the config's controller.type words)
extern const char *const ctrl_type_names[CTRL_TYPE_COUNT + 1];

// the controller of type t with its data in store, set up from def. Returns 0, or -1 for a
// type that is not registered (store untouched).
int ctrl_make(ControllerType t, CtrlStore *store, const struct SimDef *def, Controller *out);
