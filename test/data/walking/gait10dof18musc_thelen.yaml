# The 18 muscles of subject01.osim (opensim-org/opensim-models, commit 20a888b,
# Pipelines/Gait10dof18musc/OutputReference/subject01.osim: the scaled model CMC used), written by
# scripts/make_walking_trial.py with `muscle_import_osim subject01.osim -o FILE --model 3b`.
#
# Muscle parameters imported by muscle_import_osim from subject01.osim (OpenSim model 'walk_subject01')
# Units SI (N, m, rad, s; max_contraction_velocity in optimal fibre lengths per second).
# Model credits: A planar reduced gait model with 10 degrees of freedom and 18 muscles by Ajay Seth.
#   Closely based on Delp S.L., Loan J.P., Hoy M.G., Zajac F.E., Topp E.L., Rosen J.M., Thelen D.G.,
#   Anderson F.C., Seth A. Notes: 3D, 23 DOF gait model created by D.G. Thelen, Univ. of
#   Wisconsin-Madison, and Ajay Seth, Frank C. Anderson, and Scott L. Delp, Stanford University.
#   Lower extremity joint defintions based on Delp et al. (1990). Low back joint and anthropometry
#   based on Anderson and Pandy (1999, 2001). Planar knee model of Yamaguchi and Zajac (1989). Seth
#   replaced tibia translation constraints with a CustomJoint for the knee and removed the patella
#   to eliminate all kinematic constraints; insertions of the quadrucepts are handled with moving
#   points in the tibia frame as defined by Delp 1990. Number of muscles was reduced by Anderson to
#   improve simulation speed for demonstrations and is not intended to be used in research. License:
#   Creative Commons (CCBY 3.0). You are free to distribute, remix, tweak, and build upon this work,
#   even commercially, as long as you credit us for the original creation.
#   http://creativecommons.org/licenses/by/3.0/ More Information:
#   http://simtk-confluence.stanford.edu:8080/display/OpenSim/Gait+2392+and+2354+Models
# Model publications: Delp, S.L., Loan, J.P., Hoy, M.G., Zajac, F.E., Topp E.L., Rosen, J.M.: An
#   interactive graphics-based model of the lower extremity to study orthopaedic surgical
#   procedures, IEEE Transactions on Biomedical Engineering, vol. 37, pp. 757-767, 1990. Yamaguchi
#   G.T., Zajac F.E.: A planar model of the knee joint to characterize the knee extensor mechanism."
#   J . Biomech. vol. 22. pp. 1-10. 1989. Anderson F.C., Pandy M.G.: A dynamic optimization solution
#   for vertical jumping in three dimensions. Computer Methods in Biomechanics and Biomedical
#   Engineering 2:201-231, 1999. Anderson F.C., Pandy M.G.: Dynamic optimization of human walking.
#   Journal of Biomechanical Engineering 123:381-390, 2001.
# Import warnings (90):
# - all 18 muscles: Millard's active force-length curve is not imported (thelen2003 Gaussian,
#     kshape_active 0.45); OpenSim: min_norm_active_fiber_length = 0.4441,
#     transition_norm_fiber_length = 0.73, max_norm_active_fiber_length = 1.8123,
#     shallow_ascending_slope = 0.8616, minimum_value = 0
# - all 18 muscles: Millard's force-velocity curve is not imported (thelen2003 Af 0.25, Flen 1.4);
#     OpenSim: concentric_slope_at_vmax = 0, concentric_slope_near_vmax = 0.25, isometric_slope = 5,
#     eccentric_slope_at_vmax = 0, eccentric_slope_near_vmax = 0.15,
#     max_eccentric_velocity_force_multiplier = 1.4, concentric_curviness = 0.6, eccentric_curviness
#     = 0.9
# - all 18 muscles: Millard's passive force-length curve is not imported (thelen2003 exponential,
#     fmax_muscle_strain 0.6); OpenSim: strain_at_zero_force = 0, strain_at_one_norm_force = 0.7,
#     stiffness_at_low_force = (computed), stiffness_at_one_norm_force = (computed), curviness =
#     (computed)
# - all 18 muscles: Millard's tendon curve shape is not imported; only strain_at_one_norm_force ->
#     fmax_tendon_strain 0.049; OpenSim: stiffness_at_one_norm_force = (computed),
#     norm_force_at_toe_end = (computed), curviness = (computed)
# - all 18 muscles: fiber_damping is not imported (no fibre damping here); OpenSim: fiber_damping =
#     0.1
/**:
  ros__parameters:
    muscle_names: [hamstrings_r, bifemsh_r, glut_max_r, iliopsoas_r, rect_fem_r, vasti_r, gastroc_r, soleus_r, tib_ant_r, hamstrings_l, bifemsh_l, glut_max_l, iliopsoas_l, rect_fem_l, vasti_l, gastroc_l, soleus_l, tib_ant_l]
    muscles:
      hamstrings_r: {model: 3b, curves: thelen2003, max_isometric_force: 2700.0, optimal_fiber_length: 0.123631055838816, tendon_slack_length: 0.369758937646367, pennation_angle_at_optimal: 0.0, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      bifemsh_r: {model: 3b, curves: thelen2003, max_isometric_force: 804.0, optimal_fiber_length: 0.191444885177129, tendon_slack_length: 0.0984889871720488, pennation_angle_at_optimal: 0.40142573, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      glut_max_r: {model: 3b, curves: thelen2003, max_isometric_force: 1944.0, optimal_fiber_length: 0.1708506011799, tendon_slack_length: 0.0798173936678562, pennation_angle_at_optimal: 0.0, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      iliopsoas_r: {model: 3b, curves: thelen2003, max_isometric_force: 2342.0, optimal_fiber_length: 0.105172518735367, tendon_slack_length: 0.168276029976587, pennation_angle_at_optimal: 0.13962634, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      rect_fem_r: {model: 3b, curves: thelen2003, max_isometric_force: 1169.0, optimal_fiber_length: 0.130462375970093, tendon_slack_length: 0.354766110094112, pennation_angle_at_optimal: 0.08726646, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      vasti_r: {model: 3b, curves: thelen2003, max_isometric_force: 5000.0, optimal_fiber_length: 0.124678696688354, tendon_slack_length: 0.135165689867749, pennation_angle_at_optimal: 0.05235988, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      gastroc_r: {model: 3b, curves: thelen2003, max_isometric_force: 2500.0, optimal_fiber_length: 0.0901287504947768, tendon_slack_length: 0.360515001979107, pennation_angle_at_optimal: 0.29670597, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      soleus_r: {model: 3b, curves: thelen2003, max_isometric_force: 5137.0, optimal_fiber_length: 0.050288844245806, tendon_slack_length: 0.25144422122903, pennation_angle_at_optimal: 0.43633231, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      tib_ant_r: {model: 3b, curves: thelen2003, max_isometric_force: 3000.0, optimal_fiber_length: 0.0979125746841543, tendon_slack_length: 0.222801062801698, pennation_angle_at_optimal: 0.08726646, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      hamstrings_l: {model: 3b, curves: thelen2003, max_isometric_force: 2700.0, optimal_fiber_length: 0.123631055838816, tendon_slack_length: 0.369758937646367, pennation_angle_at_optimal: 0.0, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      bifemsh_l: {model: 3b, curves: thelen2003, max_isometric_force: 804.0, optimal_fiber_length: 0.191444885177129, tendon_slack_length: 0.0984889871720488, pennation_angle_at_optimal: 0.40142573, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      glut_max_l: {model: 3b, curves: thelen2003, max_isometric_force: 1944.0, optimal_fiber_length: 0.1708506011799, tendon_slack_length: 0.0798173936678562, pennation_angle_at_optimal: 0.0, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      iliopsoas_l: {model: 3b, curves: thelen2003, max_isometric_force: 2342.0, optimal_fiber_length: 0.105172518735367, tendon_slack_length: 0.168276029976587, pennation_angle_at_optimal: 0.13962634, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      rect_fem_l: {model: 3b, curves: thelen2003, max_isometric_force: 1169.0, optimal_fiber_length: 0.130462375970093, tendon_slack_length: 0.354766110094112, pennation_angle_at_optimal: 0.08726646, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      vasti_l: {model: 3b, curves: thelen2003, max_isometric_force: 5000.0, optimal_fiber_length: 0.124678696688354, tendon_slack_length: 0.135165689867749, pennation_angle_at_optimal: 0.05235988, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      gastroc_l: {model: 3b, curves: thelen2003, max_isometric_force: 2500.0, optimal_fiber_length: 0.0901287504947768, tendon_slack_length: 0.360515001979107, pennation_angle_at_optimal: 0.29670597, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      soleus_l: {model: 3b, curves: thelen2003, max_isometric_force: 5137.0, optimal_fiber_length: 0.050288844245806, tendon_slack_length: 0.25144422122903, pennation_angle_at_optimal: 0.43633231, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
      tib_ant_l: {model: 3b, curves: thelen2003, max_isometric_force: 3000.0, optimal_fiber_length: 0.0979125746841543, tendon_slack_length: 0.222801062801698, pennation_angle_at_optimal: 0.08726646, max_contraction_velocity: 10.0, fmax_tendon_strain: 0.049, activation_time_constant: 0.01, deactivation_time_constant: 0.04, min_activation: 0.01, maximum_pennation_angle: 1.4706289056333368, fmax_muscle_strain: 0.6, kshape_active: 0.45, kshape_passive: 5.0, af: 0.25, flen: 1.4, fv_linear_extrap_threshold: 0.95}
