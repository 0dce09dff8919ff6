# granular-analysis scaling: the blocks of reference_curves.dat (gnuplot index k-1 = reference k)
n_references = 6
array reference_id[6]
reference_id[1] = "wc10"
reference_id[2] = "wc20"
reference_id[3] = "lfl10"
reference_id[4] = "lfl20"
reference_id[5] = "g0_L10"
reference_id[6] = "g0_L20"
