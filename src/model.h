/* What never changes after a body is created (src/model.c): the def as created, the rest shape,
 * the triangles and what is derived from them alone (the faces' neighbours, the extent, the rest
 * volume, the rest shape's kept fibers). A body and its copies (fbf_body_clone) share one model,
 * reference-counted: a copy neither validates nor culls again, and ten copies of an organ hold one
 * rest shape. Read-only once made, so copies on different threads read it at once. */
#ifndef FBF_MODEL_H
#define FBF_MODEL_H

#include "fiberfluid.h"
#include "elastic.h"

typedef struct fbf__model {
    long refs;                 /* bodies holding it (atomic: fbf__refcount_add) */
    fbf_allocator allocator;   /* of the body that made it */
    fbf_body_def def;          /* as created, positions and triangles NULL */
    int N, F;                  /* vertices, triangles */
    double *rest[3];           /* [1..N] per axis: the rest shape */
    double *rest_S[3];         /* [1..N] per axis: the rest shape's S_i (Eq. 3), for linear
                                  mode's hydrostatic load (body_step.c, rest_loads) */
    int *triangles;            /* 3 F, 0-based */
    int *face_neighbours;      /* 3 F, 0-based: the face across each edge (step_checks.h) */
    double extent;             /* the rest shape's bounding-box diagonal */
    double volume;             /* the rest shape's enclosed volume */
    unsigned char *kept;       /* def.cull_concave: the rest shape's kept fibers (cull.h), else
                                  NULL */
    long kept_pairs;
    /* FBF_MODEL_ELASTIC: the rest shape's stiffness (3N x 3N, src/elastic.h), else NULL */
    double *elastic_K;
    fbf__elastic_report elastic;
} fbf__model;

/* A model of def (validated) with its rest shape and triangles copied; the derived fields are
 * the caller's to fill (src/body.c). refs = 1. FBF_E_NOMEM leaves *out NULL. */
fbf_status fbf__model_new(const fbf_body_def *def, const fbf_allocator *a, fbf__model **out);
/* One more holder of m; m. */
fbf__model *fbf__model_share(fbf__model *m);
/* One holder less; the last frees it (NULL is harmless). */
void fbf__model_release(fbf__model *m);

#endif
