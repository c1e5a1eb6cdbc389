command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk36@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk45 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk36_calibrated.yaml
date: '2026-12-15T08:11:35+00:00'
base_parameters: config/ceinms_lowerlimb_r.yaml
windows:
- trial: test/data/ceinms/data/walk36
  start_s: 8.0
  end_s: 10.5
- trial: test/data/ceinms/data/walk36
  start_s: 22.0
  end_s: 24.5
- trial: test/data/ceinms/data/walk36
  start_s: 36.0
  end_s: 38.5
- trial: test/data/ceinms/data/walk36
  start_s: 50.0
  end_s: 52.5
validation:
- test/data/ceinms/data/walk45
dofs:
- ankle_angle_r
- knee_angle_r
objective: 1.1506703577029922
optimiser: cma
seed: 1
generations: 300
evaluations: 4800
seconds: 54.47
workers: 2
geometry:
  source: geometry file
  file: config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz
  sha256: 756e09bb664f91048cf08976f7e2df6a1a0566dc78aea14a9da6cff05eaf3148
  model:
    file: gait2392.osim
    name: 3DGaitModel2392
    sha256: b6bfb8bb76997fd6a30e91812511d533ead75f7ff3f8fc47168644585165ec10
  opensim_version: 4.6-2026-06-22-85aaf64
  trials:
    test/data/ceinms/data/walk36:
      clamped_frames: {}
      defaulted_coordinates: {}
      unused_coordinates:
      - mtp_angle_r
    test/data/ceinms/data/walk45:
      clamped_frames: {}
      defaulted_coordinates: {}
      unused_coordinates:
      - mtp_angle_r
versions:
  python: 3.11.7
  numpy: 2.4.6
  scipy: 1.17.1
  cma: 4.6.0
  distributed: 2026.11.0
setup:
  file: null
  channels:
    tib_ant_r:
    - tib_ant_r
    soleus_r:
    - soleus_r
    med_gas_r:
    - med_gas_r
    lat_gas_r:
    - lat_gas_r
    rect_fem_r:
    - rect_fem_r
    vas_med_r:
    - vas_med_r
    - vas_int_r
    vas_lat_r:
    - vas_lat_r
    - vas_int_r
    bifemlh_r:
    - bifemlh_r
    - bifemsh_r
    semimem_r:
    - semimem_r
  strength_groups:
    dorsiflexors:
    - tib_ant_r
    soleus:
    - soleus_r
    gastrocnemii:
    - med_gas_r
    - lat_gas_r
    rectus_femoris:
    - rect_fem_r
    vasti:
    - vas_med_r
    - vas_int_r
    - vas_lat_r
    hamstrings:
    - bifemlh_r
    - semimem_r
    - bifemsh_r
  ranges:
    strength:
    - 0.5
    - 1.5
    shape_factor:
    - -2.999
    - -0.001
    tendon_slack_length:
    - 0.95
    - 1.05
    optimal_fiber_length:
    - 0.975
    - 1.025
    delay:
    - 0.0
    - 0.25
  calibrate:
  - strength
  - shape_factor
  - tendon_slack_length
  - optimal_fiber_length
  - delay
emg_rest:
  percentile: 1.0
  levels:
    test/data/ceinms/data/walk36:
      bifemlh_r: 0.00152696
      lat_gas_r: 0.00459236
      med_gas_r: 0.00574616
      rect_fem_r: 0.00185188
      semimem_r: 0.00229292
      soleus_r: 0.00102096
      tib_ant_r: 0.00560248
      vas_lat_r: 0.0
      vas_med_r: 0.00401216
    test/data/ceinms/data/walk45:
      bifemlh_r: 0.00480321
      lat_gas_r: 0.00561477
      med_gas_r: 0.014920220000000001
      rect_fem_r: 0.003156
      semimem_r: 0.00806048
      soleus_r: 0.06242118
      tib_ant_r: 0.014628450000000001
      vas_lat_r: 0.0008234100000000001
      vas_med_r: 0.00420104
activation:
  delay_s: 0.1717358548571207
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -0.00723022744994628
    soleus_r: -2.9938597142716183
    med_gas_r: -2.9986796869114376
    lat_gas_r: -0.0014056349948301516
    rect_fem_r: -2.057300740474455
    vas_med_r: -0.031762753886251716
    vas_int_r: -0.255346592830338
    vas_lat_r: -0.016917027191918343
    bifemlh_r: -2.990401765919119
    semimem_r: -0.017815564348947266
    bifemsh_r: -0.041136546365725835
calibrated:
  strength.dorsiflexors: 0.5006156387803866
  strength.soleus: 1.305403511046954
  strength.gastrocnemii: 0.7425530351542453
  strength.rectus_femoris: 0.9844076119668522
  strength.vasti: 0.5006611113477463
  strength.hamstrings: 0.8756025117172943
  shape_factor.tib_ant_r: -0.00723022744994628
  shape_factor.soleus_r: -2.9938597142716183
  shape_factor.med_gas_r: -2.9986796869114376
  shape_factor.lat_gas_r: -0.0014056349948301516
  shape_factor.rect_fem_r: -2.057300740474455
  shape_factor.vas_med_r: -0.031762753886251716
  shape_factor.vas_int_r: -0.255346592830338
  shape_factor.vas_lat_r: -0.016917027191918343
  shape_factor.bifemlh_r: -2.990401765919119
  shape_factor.semimem_r: -0.017815564348947266
  shape_factor.bifemsh_r: -0.041136546365725835
  tendon_slack_length.tib_ant_r: 0.9976972376818721
  tendon_slack_length.soleus_r: 1.049818833814215
  tendon_slack_length.med_gas_r: 1.0197444836020946
  tendon_slack_length.lat_gas_r: 0.9500034096938922
  tendon_slack_length.rect_fem_r: 1.0098787541879006
  tendon_slack_length.vas_med_r: 1.0495571995360016
  tendon_slack_length.vas_int_r: 1.0365654981559485
  tendon_slack_length.vas_lat_r: 1.0499068930726483
  tendon_slack_length.bifemlh_r: 0.9500036561165864
  tendon_slack_length.semimem_r: 0.9936306674612465
  tendon_slack_length.bifemsh_r: 1.014907498120267
  optimal_fiber_length.tib_ant_r: 0.9878440552652696
  optimal_fiber_length.soleus_r: 0.99888374966573
  optimal_fiber_length.med_gas_r: 0.9757929346261747
  optimal_fiber_length.lat_gas_r: 0.9756319382113916
  optimal_fiber_length.rect_fem_r: 0.9756322738896394
  optimal_fiber_length.vas_med_r: 1.0106875050390105
  optimal_fiber_length.vas_int_r: 1.0244862529951018
  optimal_fiber_length.vas_lat_r: 0.9776101203432123
  optimal_fiber_length.bifemlh_r: 1.00598880005362
  optimal_fiber_length.semimem_r: 0.9962676250085147
  optimal_fiber_length.bifemsh_r: 1.0190626604913373
  delay: 0.1717358548571207
