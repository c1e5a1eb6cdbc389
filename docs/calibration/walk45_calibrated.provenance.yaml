command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk45@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk36 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk45_calibrated.yaml
date: '2026-12-15T08:12:36+00:00'
base_parameters: config/ceinms_lowerlimb_r.yaml
windows:
- trial: test/data/ceinms/data/walk45
  start_s: 8.0
  end_s: 10.5
- trial: test/data/ceinms/data/walk45
  start_s: 22.0
  end_s: 24.5
- trial: test/data/ceinms/data/walk45
  start_s: 36.0
  end_s: 38.5
- trial: test/data/ceinms/data/walk45
  start_s: 50.0
  end_s: 52.5
validation:
- test/data/ceinms/data/walk36
dofs:
- ankle_angle_r
- knee_angle_r
objective: 1.3131582314320223
optimiser: cma
seed: 1
generations: 300
evaluations: 4800
seconds: 51.12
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
    test/data/ceinms/data/walk45:
      clamped_frames: {}
      defaulted_coordinates: {}
      unused_coordinates:
      - mtp_angle_r
    test/data/ceinms/data/walk36:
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
activation:
  delay_s: 0.1525614682854043
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -0.3970865975222746
    soleus_r: -2.998468074671872
    med_gas_r: -0.27322553561535257
    lat_gas_r: -0.5838623860127758
    rect_fem_r: -2.20495890755757
    vas_med_r: -0.011376649184669407
    vas_int_r: -0.007294772584085063
    vas_lat_r: -0.06495563264709725
    bifemlh_r: -2.997366332708577
    semimem_r: -0.004020317833782983
    bifemsh_r: -1.0881062667136518
calibrated:
  strength.dorsiflexors: 0.9117306863110498
  strength.soleus: 1.1441997732389018
  strength.gastrocnemii: 1.498501254348512
  strength.rectus_femoris: 1.1747836076666447
  strength.vasti: 0.5012670752391473
  strength.hamstrings: 0.7354005102966243
  shape_factor.tib_ant_r: -0.3970865975222746
  shape_factor.soleus_r: -2.998468074671872
  shape_factor.med_gas_r: -0.27322553561535257
  shape_factor.lat_gas_r: -0.5838623860127758
  shape_factor.rect_fem_r: -2.20495890755757
  shape_factor.vas_med_r: -0.011376649184669407
  shape_factor.vas_int_r: -0.007294772584085063
  shape_factor.vas_lat_r: -0.06495563264709725
  shape_factor.bifemlh_r: -2.997366332708577
  shape_factor.semimem_r: -0.004020317833782983
  shape_factor.bifemsh_r: -1.0881062667136518
  tendon_slack_length.tib_ant_r: 1.043960205094345
  tendon_slack_length.soleus_r: 1.0499879125513327
  tendon_slack_length.med_gas_r: 1.0495237887878863
  tendon_slack_length.lat_gas_r: 0.9500000506099499
  tendon_slack_length.rect_fem_r: 1.0136510919330703
  tendon_slack_length.vas_med_r: 1.0476586974735025
  tendon_slack_length.vas_int_r: 1.0489995350978607
  tendon_slack_length.vas_lat_r: 1.049872987584977
  tendon_slack_length.bifemlh_r: 1.0120171415269938
  tendon_slack_length.semimem_r: 0.9506663159257652
  tendon_slack_length.bifemsh_r: 0.9762260053589706
  optimal_fiber_length.tib_ant_r: 0.9984290101051289
  optimal_fiber_length.soleus_r: 1.012044197030827
  optimal_fiber_length.med_gas_r: 1.0096613592089028
  optimal_fiber_length.lat_gas_r: 0.9754700950539833
  optimal_fiber_length.rect_fem_r: 0.9899407424559178
  optimal_fiber_length.vas_med_r: 1.0193879891522082
  optimal_fiber_length.vas_int_r: 1.0178969684871473
  optimal_fiber_length.vas_lat_r: 1.0068742713857444
  optimal_fiber_length.bifemlh_r: 1.0165878809447892
  optimal_fiber_length.semimem_r: 0.9893054305523411
  optimal_fiber_length.bifemsh_r: 1.0189849104643423
  delay: 0.1525614682854043
