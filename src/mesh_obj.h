/* The OBJ reader with its limits as arguments (src/mesh_obj.c): fbf_mesh_load_obj is this with
 * the header's FBF_OBJ_MAX_* limits; the tests give small ones, so that a file that never ends
 * is refused in a moment. */
#ifndef FBF_MESH_OBJ_H
#define FBF_MESH_OBJ_H

#include "fiberfluid.h"

typedef struct fbf__obj_limits {
    long long max_line;      /* bytes of one line, without its line ending */
    long long max_vertices;  /* `v` lines */
    long long max_triangles; /* triangles, after fanning */
    long long max_bytes;     /* bytes of the whole file */
} fbf__obj_limits;

/* FBF_OBJ_MAX_LINE, FBF_OBJ_MAX_VERTICES, FBF_OBJ_MAX_TRIANGLES, FBF_OBJ_MAX_BYTES. */
fbf__obj_limits fbf__obj_default_limits(void);

/* fbf_mesh_load_obj under the given limits (each > 0). */
fbf_status fbf__mesh_load_obj_limited(const char *path, const fbf_allocator *allocator,
                                      const fbf__obj_limits *limits, fbf_mesh *out, char *error,
                                      size_t error_size);

#endif
