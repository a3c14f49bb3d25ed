# Lever mechanism, unconstrained optimum (thesis Table 1), dimensionless.
# The thesis gives no cable constant for this set. With Table 1 as printed, L* = 0.7942
# (0.79415-0.79418) is reproduced for cable_constant 786 ... 800; 790 is used here.
# Below about 785 the in-band run splits (L* ~ 0.64); 800-850 gives 0.7940-0.7941;
# above about 850 the band moves (L* ~ 0.49). See msg_docs/design_presets.md.
motor_radius: 0.3997
spring_radius: 0.1612
guide_radius: 0.0660
lever_length: 0.6609
spring_length: 1.4881
theta_i_deg: 60.703
spring_constant: 6.5383
pretension: 0.0
cable_constant: 790.0
