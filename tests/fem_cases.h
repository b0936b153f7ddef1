/* The validation cases (docs/validation.md): each FEM reference of validation/data run through
 * the library with either model, on a mesh of a given resolution. tests/test_fem.c asserts a
 * tolerance per row; `fbf-tests --validation-table` (make validation) prints the table. */
#ifndef FBF_TEST_FEM_CASES_H
#define FBF_TEST_FEM_CASES_H

#include "fiberfluid.h"

typedef enum fem_case {
    FEM_SPHERE_HUNG,   /* bottom pole's u_z, cap z >= 0.8 fixed, gravity -z */
    FEM_PROLATE_HUNG,  /* a = 0.8, c = 1.5625 */
    FEM_OBLATE_HUNG,   /* a = 1.25, c = 0.64 */
    FEM_DOME_GRAVITY,  /* h = 1: apex u_z, base fixed, gravity +z (away from the base) */
    FEM_DOME_FLAT,     /* the same with h = 0.6 */
    FEM_DOME_PADDLE,   /* paddle force at delta / h = 0.1 */
    FEM_PLATES_02,     /* the sphere between plates: force at delta / R = 0.02 */
    FEM_PLATES_10,     /* ... at 0.1 */
    FEM_PLATES_20,     /* ... at 0.2 */
    FEM_PLATES_EXPONENT, /* d ln F / d ln delta from 0.05 to 0.2 */
    FEM_DOME_EXPONENT,   /* the paddle's, from 0.05 to 0.2 */
    FEM_CASE_COUNT
} fem_case;

typedef enum fem_level { FEM_COARSE, FEM_FINE } fem_level; /* 642 (domes ~570), 2562 (~2340) */

typedef struct fem_result {
    double value;     /* the library's, in units E = rho g = R = 1 */
    double reference; /* the FEM's (validation/data) */
    double error;     /* value / reference - 1 (exponents: value - reference) */
    int vertices;
    double seconds;
    char note[96];    /* what failed, if anything */
} fem_result;

const char *fem_case_name(fem_case c);
/* Whether the case's value is an exponent (its error absolute, not relative). */
int fem_case_is_exponent(fem_case c);
/* Runs case c with model (young = E = 1 for the fibers) at level; FBF_OK or what failed (the
 * note says). The reference file's folder: $FBF_VALIDATION_DATA, default validation/data. */
fbf_status fem_run(fem_case c, fbf_model model, fem_level level, fem_result *out);
/* Prints the markdown table of every case, both models, at the coarse level and, when fine is
 * nonzero, the fine level too. Returns 0 when every run succeeded. */
int fem_print_table(int fine);

#endif
