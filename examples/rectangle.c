/* The paper's rectangle (Eq. 8): four corners, the lower left fixed, the lower right sliding,
 * 1680 pulling both upper corners up. Prints the intermediate results and the corners.
 * Uses the paper layer, 1-based, exactly in the order of the paper's routines. */
#include <fiberfluid/paper.h>

#include <stdio.h>

static int check(fbf_status st, const char *what)
{
    if (st != FBF_OK) fprintf(stderr, "%s: %s\n", what, fbf_status_string(st));
    return st != FBF_OK;
}

static void print_system(const fbf_paper *p)
{
    int i, j;
    printf("matrix A (%d x %d):\n", p->n, p->n);
    for (i = 1; i <= p->n; i++) {
        for (j = 1; j <= p->n; j++) printf(" %10.4g", p->A[i][j]);
        printf("\n");
    }
    printf("vector B:");
    for (i = 1; i <= p->n; i++) printf(" %g", p->B[i]);
    printf("\n");
}

int main(void)
{
    static const double x[] = {0, -15, 15, 15, -15}, y[] = {0, -20, -20, 20, 20};
    fbf_paper p;
    int i;
    if (check(fbf_paper_init(&p, 2, 4, 4, NULL), "fbf_paper_init")) return 1;
    for (i = 1; i <= 4; i++) { /* corners counter-clockwise; edge i runs from corner i to i+1 */
        p.X[i] = x[i];
        p.Y[i] = y[i];
        p.V[1][i] = i;
        p.V[2][i] = i % 4 + 1;
    }
    p.Yx = p.Yy = 360.0;
    p.Fixed[1] = p.Fixed[1 + 4] = 1; /* lower left corner: x and y */
    p.Fixed[2 + 4] = 1;              /* lower right corner: y only */
    p.ForceY[3] = p.ForceY[4] = 1680.0;

    if (check(fbf_vector_A(&p), "vector_A") || check(fbf_neighborhoods(&p), "neighborhoods") ||
        check(fbf_vector_S(&p), "vector_S") || check(fbf_matrix_A(&p), "matrix_A") ||
        check(fbf_vector_B(&p), "vector_B")) {
        fbf_paper_free(&p);
        return 1;
    }
    for (i = 1; i <= 4; i++)
        printf("S_%d = (%g, %g), |S_%d| = %g\n", i, p.PerpendicularVertexX[i],
               p.PerpendicularVertexY[i], i, p.PerpendicularVertex[i]);
    print_system(&p);
    if (check(fbf_lu_decompose(p.A, p.n, p.indx, NULL), "lu_decompose") ||
        check(fbf_lu_backsubstitute(p.A, p.n, p.indx, p.B), "lu_backsubstitute")) {
        fbf_paper_free(&p);
        return 1;
    }
    printf("solution x:");
    for (i = 1; i <= p.n; i++) printf(" %.9g", p.B[i]);
    printf("\nP = %.9g\n", p.B[p.n]);
    for (i = 1; i <= 4; i++)
        printf("corner %d: %.9g %.9g\n", i, p.X[i] + p.B[i], p.Y[i] + p.B[i + 4]);
    fbf_paper_free(&p);
    return 0;
}
