# Slot mechanism, thesis Table 2 optimum, dimensionless (1 unit = 50 mm).
# The thesis gives no cable constant for it; 45000 is the Appendix A script's start value.
# L* (exact tracking of T = delta^2, collision constraints on): 1.035 here, thesis 1.1685
# (see msg_docs/design_presets.md).
motor_radius: 0.2394
spring_radius: 0.1371
guide_radius: 0.2321
lever_length: 0.5291
spring_length: 0.7537
theta_i_deg: 62.640
spring_constant: 3.5121
pretension: 0.0221
cable_constant: 45000.0
