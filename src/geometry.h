/* The internals of the paper's geometry routines (src/geometry.c), for the body. */
#ifndef FBF_GEOMETRY_H
#define FBF_GEOMETRY_H

#include "fiberfluid.h"

#include <stddef.h>

struct fbf_paper;

/* fbf_vector_A without its checks of the faces' indices and of the positions, for faces that
 * passed them (a non-finite position still fails: FBF_E_NOT_FINITE). */
fbf_status fbf__face_areas(struct fbf_paper *p);
/* fbf_vector_A, fbf_neighborhoods and fbf_vector_S of the rest shape; on failure err names the
 * triangle or vertex (0-based, as the host API's messages) that failed. */
fbf_status fbf__rest_geometry(struct fbf_paper *p, char *err, size_t size);

#endif
