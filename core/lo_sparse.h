/*
 * lo_sparse.h: the fixed sparsity patterns that landopt's Jacobians are delivered in.
 *
 * A pattern is a list of (row, col) pairs in triplet form, sorted by column and then row, with no
 * duplicates, so it is both IPOPT's triplet format and, with colptr, compressed sparse column
 * (CSC) for SuiteSparse. A pattern is computed once at setup; an evaluation fills a caller-owned
 * values array of length nnz in the same order and never allocates.
 */
#ifndef LO_SPARSE_H
#define LO_SPARSE_H

typedef struct lo_sparse_pattern {
    int nrow, ncol; /* matrix shape */
    int nnz;        /* number of structural nonzeros */
    int *row;       /* [nnz] row index of each entry (0-based) */
    int *col;       /* [nnz] column index of each entry (0-based), non-decreasing */
    int *colptr;    /* [ncol + 1] CSC column starts into row/col/values */
} lo_sparse_pattern;

#endif
