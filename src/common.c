/* Status strings, version, allocator defaults. */

#include "common.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fbf_version(void) { return FBF_VERSION_NUMBER; }
const char *fbf_version_string(void) { return FBF_VERSION_STRING; }

const char *fbf_status_string(fbf_status status)
{
    switch (status) {
    case FBF_OK: return "success";
    case FBF_E_INVALID_ARGUMENT: return "invalid argument";
    case FBF_E_NOMEM: return "out of memory";
    case FBF_E_BAD_MESH: return "bad mesh";
    case FBF_E_SINGULAR: return "singular system (too few fixed degrees of freedom?)";
    case FBF_E_NOT_FINITE: return "not a finite number";
    case FBF_E_IO: return "input/output or parse error";
    case FBF_E_UNSUPPORTED: return "not supported by this build";
    case FBF_E_CANCELLED: return "cancelled";
    case FBF_E_DIVERGED: return "diverged (the result would no longer be a body)";
    }
    return "unknown status";
}

static void *default_alloc(size_t size, void *user)
{
    (void)user;
    return malloc(size);
}

static void default_free(void *ptr, void *user)
{
    (void)user;
    free(ptr);
}

fbf_allocator fbf__allocator_or_default(const fbf_allocator *a)
{
    fbf_allocator d;
    if (a && a->alloc && a->free) return *a;
    d.alloc = default_alloc;
    d.free = default_free;
    d.user = NULL;
    return d;
}

void *fbf__calloc(const fbf_allocator *a, size_t count, size_t size)
{
    fbf_allocator al = fbf__allocator_or_default(a);
    void *p;
    if (size != 0 && count > SIZE_MAX / size) return NULL;
    if (count * size == 0) count = size = 1;
    p = al.alloc(count * size, al.user);
    if (p) memset(p, 0, count * size);
    return p;
}

void fbf__free(const fbf_allocator *a, void *ptr)
{
    fbf_allocator al = fbf__allocator_or_default(a);
    if (ptr) al.free(ptr, al.user);
}

void fbf__vmessage(char *buf, size_t size, const char *format, va_list ap)
{
    if (buf && size > 0) vsnprintf(buf, size, format, ap);
}

void fbf__message(char *buf, size_t size, const char *format, ...)
{
    va_list ap;
    va_start(ap, format);
    fbf__vmessage(buf, size, format, ap);
    va_end(ap);
}

fbf_status fbf__mesh_alloc(const fbf_allocator *al, int nv, int nt, fbf_mesh *out)
{
    out->positions = fbf__calloc(al, 3 * (size_t)nv, sizeof(double));
    out->triangles = fbf__calloc(al, 3 * (size_t)nt, sizeof(int));
    if (!out->positions || !out->triangles) {
        fbf__free(al, out->positions);
        fbf__free(al, out->triangles);
        memset(out, 0, sizeof *out);
        return FBF_E_NOMEM;
    }
    out->vertex_count = nv;
    out->triangle_count = nt;
    out->allocator = *al;
    return FBF_OK;
}
