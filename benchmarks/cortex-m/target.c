/*
 * target.c - the Cortex-M4F side of the instruction-count harness (README.md here):
 * the runtime's table and decision objects in .bss, nothing else. The host
 * (cortexm_count.c) loads the linked image into the Unicorn engine, writes the
 * table and the aircraft states into emulated memory and calls the runtime's
 * functions (flock_table_open, flock_table_decide, flock_table_action)
 * directly, counting every instruction they execute.
 */
#include "flock/table.h"

flock_table_t flock_target_table;
flock_decision_t flock_target_decision;
flock_aircraft_t flock_target_aircraft[2];
int8_t flock_target_action;

/* Keeps the runtime's entry points in the image (the linker drops what is unused). */
void *const flock_target_keep[] = {(void *)flock_table_open, (void *)flock_table_decide,
                                   (void *)flock_table_action};

void flock_target_entry(void);
void flock_target_entry(void)
{
    for (;;) {
    }
}
