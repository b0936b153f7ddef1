/* The step context's message (step_ctx.h). */
#include "step_ctx.h"

#include "common.h"

#include <stdarg.h>

fbf_status fbf__step_fail(fbf__step_ctx *ctx, fbf_status st, const char *format, ...)
{
    va_list ap;
    va_start(ap, format);
    fbf__vmessage(ctx->error, ctx->error_size, format, ap);
    va_end(ap);
    return st;
}
