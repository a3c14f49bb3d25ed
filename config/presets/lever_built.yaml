# Lever mechanism as built (thesis Table 1, constrained optimum), dimensionless:
# 1 unit = motor-to-guide pulley centre distance (50 mm on the prototype).
# R_M and K_c as in the thesis script (Appendix B): 0.23944 and 485.67.
motor_radius: 0.23944
spring_radius: 0.1498
guide_radius: 0.232
lever_length: 0.4958
spring_length: 0.57977
theta_i_deg: 64.663
spring_constant: 3.7411
pretension: 0.0
cable_constant: 485.67
