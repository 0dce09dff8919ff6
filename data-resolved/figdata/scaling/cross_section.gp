# granular-analysis scaling: the blocks of cross_section.dat
n_cross = 7
array cross_case[7]
cross_case[1] = "phi550_g1e-07"
cross_case[2] = "phi550_g2e-06"
cross_case[3] = "phi550_g3e-06"
cross_case[4] = "phi570_g1e-07"
cross_case[5] = "phi570_g3e-06"
cross_case[6] = "phi570_g5e-06"
cross_case[7] = "phi570_g1e-05"
