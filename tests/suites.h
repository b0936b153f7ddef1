/* One Check suite per test file; tests/main.c runs them all (or the one named on argv). */
#ifndef FBF_TEST_SUITES_H
#define FBF_TEST_SUITES_H

#include <check.h>

Suite *geometry_suite(void);  /* test_geometry.c: Table 1, neighborhoods, Eq. 1-2 */
Suite *lu_suite(void);        /* test_lu.c: in-place LU and back-substitution */
Suite *cholesky_suite(void);  /* test_cholesky.c: dense Cholesky and its solves */
Suite *solvers_suite(void);   /* test_solvers.c: every solver gives the same answer */
Suite *cull_suite(void);      /* test_cull.c: segment-triangle test, BVH, fiber culling */
Suite *concave_suite(void);   /* test_concave.c: culled bodies through the host API */
Suite *sparse_suite(void);    /* test_sparse.c: CHOLMOD and KLU wrappers (src/sparse.c) */
Suite *mesh_suite(void);      /* test_mesh.c: OBJ I/O and the generators */
Suite *paper_suite(void);     /* test_paper.c: the rectangle and the sphere through the paper layer */
Suite *body_suite(void);      /* test_body.c: the host API's stepping semantics */
Suite *validation_suite(void); /* test_validation.c: bad input gets a status and changes nothing */
Suite *embed_suite(void);     /* test_embed.c: allocator, threads, determinism */
Suite *breast_suite(void);    /* test_breast.c: the Eq. 9 compression study */
Suite *abi_suite(void);       /* test_abi.c: structs that grow, the version */
Suite *hardening_suite(void); /* test_hardening.c: the audit's findings, determinism */
Suite *steps_suite(void);     /* test_steps.c: exact volume, orders, divergence, stats */
Suite *tools_suite(void);     /* test_tools.c: rigid tools, frictionless contact */
Suite *setters_suite(void);   /* test_setters.c: material and batch setters */
Suite *interactive_suite(void); /* test_interactive.c: CG between factorizations */
Suite *mesh_check_suite(void); /* test_mesh_check.c: fbf_mesh_check and fbf_mesh_repair */
Suite *mesh_quality_suite(void); /* test_mesh_quality.c: slivers, creases and fold-backs */
Suite *snapshot_suite(void);  /* test_snapshot.c: a failed step leaves no trace (twins) */
Suite *readout_names_suite(void); /* test_readout_names.c: the get_ names equal the old names */
Suite *rows_suite(void);      /* test_rows.c: small dense solvers, the state table, the planner */
Suite *units_suite(void);     /* test_units.c: CG, Cholesky, columns, contact LCP, volume by hand */
Suite *grab_suite(void);      /* test_grab.c: grabbing a patch (liver2's drag, force, release) */
Suite *elastic_suite(void);   /* test_elastic.c: the elastic model's exact solutions, objectivity */
Suite *fem_suite(void);       /* test_fem.c: both models against the FEM references */
Suite *haptic_suite(void);    /* test_haptic.c: ticks against full steps, threads */
Suite *frames_suite(void);    /* test_frames.c: lean drag frames, cached read-outs */
Suite *float_input_suite(void); /* test_float_input.c: float/uint32 strided input, vertex normals */
Suite *corpus_suite(void);    /* test_corpus.c: the shared and generated meshes hung, squeezed, dragged */
Suite *select_suite(void);    /* test_select.c: fbf_select_vertices, the selection words */

/* test_hardening.c: prints the state hashes of one run per solver (fbf-tests --state-hashes). */
int test_print_state_hashes(void);

#endif
