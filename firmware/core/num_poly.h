/*
 * num_poly.h - polynomial coefficients shared by both backends' sin/cos.
 *
 * On one quadrant, u in [0, 1):
 *   sin(pi/2 u) ~ u (S1 + u^2 (S3 + u^2 (S5 + u^2 (S7 + u^2 S9))))
 *   cos(pi/2 u) ~ C0 + u^2 (C2 + u^2 (C4 + u^2 (C6 + u^2 C8)))
 * Minimax fits (Lawson iteration on 16k points) made for this project;
 * max error 3.4e-9 (sin) and 4.7e-8 (cos) in exact arithmetic.
 */
#ifndef HAAC_NUM_POLY_H
#define HAAC_NUM_POLY_H

#define NUM_POLY_S1 1.5707962900222683
#define NUM_POLY_S3 (-0.6459633598637335)
#define NUM_POLY_S5 0.07968848052988131
#define NUM_POLY_S7 (-0.0046722279057858085)
#define NUM_POLY_S9 0.00015082055522397386

#define NUM_POLY_C0 0.9999999534974752
#define NUM_POLY_C2 (-1.2336982150746671)
#define NUM_POLY_C4 0.25365074607341187
#define NUM_POLY_C6 (-0.02081062940178019)
#define NUM_POLY_C8 0.0008581914392915557

/* 2^32 / (2 pi): radians to a 32-bit turn phase. */
#define NUM_TURNS_PER_RAD_Q32 683565275.57643158

#endif /* HAAC_NUM_POLY_H */
