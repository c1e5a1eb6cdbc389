command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk36@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk45 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk36_calibrated.yaml
date: '2026-12-24T06:18:18+00:00'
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
tasks:
  test/data/ceinms/data/walk36:
    windows: 4
    weight_per_window: 1.0
validation:
- test/data/ceinms/data/walk45
dofs:
- ankle_angle_r
- knee_angle_r
objective: 1.238616275029535
data_objective: 1.2003779335551095
prior:
  weight: 0.01
  selection: cross-validation
  start_values:
    strength.dorsiflexors: 1.0
    strength.soleus: 1.0
    strength.gastrocnemii: 1.0
    strength.rectus_femoris: 1.0
    strength.vasti: 1.0
    strength.hamstrings: 1.0
    shape_factor.tib_ant_r: -0.5
    shape_factor.soleus_r: -0.5
    shape_factor.med_gas_r: -0.5
    shape_factor.lat_gas_r: -0.5
    shape_factor.rect_fem_r: -0.5
    shape_factor.vas_med_r: -0.5
    shape_factor.vas_int_r: -0.5
    shape_factor.vas_lat_r: -0.5
    shape_factor.bifemlh_r: -0.5
    shape_factor.semimem_r: -0.5
    shape_factor.bifemsh_r: -0.5
    tendon_slack_length.tib_ant_r: 1.0
    tendon_slack_length.soleus_r: 1.0
    tendon_slack_length.med_gas_r: 1.0
    tendon_slack_length.lat_gas_r: 1.0
    tendon_slack_length.rect_fem_r: 1.0
    tendon_slack_length.vas_med_r: 1.0
    tendon_slack_length.vas_int_r: 1.0
    tendon_slack_length.vas_lat_r: 1.0
    tendon_slack_length.bifemlh_r: 1.0
    tendon_slack_length.semimem_r: 1.0
    tendon_slack_length.bifemsh_r: 1.0
    optimal_fiber_length.tib_ant_r: 1.0
    optimal_fiber_length.soleus_r: 1.0
    optimal_fiber_length.med_gas_r: 1.0
    optimal_fiber_length.lat_gas_r: 1.0
    optimal_fiber_length.rect_fem_r: 1.0
    optimal_fiber_length.vas_med_r: 1.0
    optimal_fiber_length.vas_int_r: 1.0
    optimal_fiber_length.vas_lat_r: 1.0
    optimal_fiber_length.bifemlh_r: 1.0
    optimal_fiber_length.semimem_r: 1.0
    optimal_fiber_length.bifemsh_r: 1.0
    delay: 0.1
  cross_validation:
    folds:
    - walk36 8-10.5 s
    - walk36 22-24.5 s
    - walk36 36-38.5 s
    - walk36 50-52.5 s
    generations: 30
    held_out_objective:
      0.0:
      - 0.475461
      - 0.349115
      - 0.392908
      - 0.389157
      0.01:
      - 0.382824
      - 0.37043
      - 0.387132
      - 0.446246
      0.1:
      - 0.377153
      - 0.362657
      - 0.397523
      - 0.453176
      1.0:
      - 0.441022
      - 0.50675
      - 0.563376
      - 0.523736
    chosen: 0.01
optimiser: cma
seed: 1
generations: 300
evaluations: 4800
seconds: 34.29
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
  widened_beyond_defaults: {}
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
  delay_s: 0.1682994468713388
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -0.8020692004116516
    soleus_r: -2.9306869742367145
    med_gas_r: -2.7495695633642314
    lat_gas_r: -0.2952530568814886
    rect_fem_r: -1.9962179853815534
    vas_med_r: -0.06188654773853752
    vas_int_r: -0.008555527216085768
    vas_lat_r: -0.046893305290885756
    bifemlh_r: -1.7458623459782174
    semimem_r: -0.0010210473294285372
    bifemsh_r: -0.008129628913902565
calibrated:
  strength.dorsiflexors: 0.6087930133567269
  strength.soleus: 1.0910963907883577
  strength.gastrocnemii: 0.7371972535180737
  strength.rectus_femoris: 1.0478883197753956
  strength.vasti: 0.500349834691235
  strength.hamstrings: 0.9976506807708666
  shape_factor.tib_ant_r: -0.8020692004116516
  shape_factor.soleus_r: -2.9306869742367145
  shape_factor.med_gas_r: -2.7495695633642314
  shape_factor.lat_gas_r: -0.2952530568814886
  shape_factor.rect_fem_r: -1.9962179853815534
  shape_factor.vas_med_r: -0.06188654773853752
  shape_factor.vas_int_r: -0.008555527216085768
  shape_factor.vas_lat_r: -0.046893305290885756
  shape_factor.bifemlh_r: -1.7458623459782174
  shape_factor.semimem_r: -0.0010210473294285372
  shape_factor.bifemsh_r: -0.008129628913902565
  tendon_slack_length.tib_ant_r: 0.994741629462459
  tendon_slack_length.soleus_r: 0.997918748272246
  tendon_slack_length.med_gas_r: 1.0164171674547053
  tendon_slack_length.lat_gas_r: 0.9500018433266857
  tendon_slack_length.rect_fem_r: 0.9956120633112635
  tendon_slack_length.vas_med_r: 1.0207911704589998
  tendon_slack_length.vas_int_r: 1.0380499142239228
  tendon_slack_length.vas_lat_r: 1.030384396057477
  tendon_slack_length.bifemlh_r: 0.9500787437151702
  tendon_slack_length.semimem_r: 0.9975106584751131
  tendon_slack_length.bifemsh_r: 0.9770375509790847
  optimal_fiber_length.tib_ant_r: 1.0013104214660307
  optimal_fiber_length.soleus_r: 1.0023519196508153
  optimal_fiber_length.med_gas_r: 0.9910890213062464
  optimal_fiber_length.lat_gas_r: 0.976562488352248
  optimal_fiber_length.rect_fem_r: 1.0127973601147469
  optimal_fiber_length.vas_med_r: 1.0110802933943586
  optimal_fiber_length.vas_int_r: 1.0059231133548276
  optimal_fiber_length.vas_lat_r: 1.0056478711098251
  optimal_fiber_length.bifemlh_r: 0.9765629042858438
  optimal_fiber_length.semimem_r: 1.001749205587824
  optimal_fiber_length.bifemsh_r: 0.9974999481829917
  delay: 0.1682994468713388
identifiability:
- name: strength.dorsiflexors
  value: 0.6087930133567269
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 0.243021283402157
  spread: 3.1405491679421447
  spread_alone: 0.31230234735192286
  partner: shape_factor.tib_ant_r
  cma_sd: 0.028294266095521027
  undetermined: true
- name: strength.soleus
  value: 1.0910963907883577
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 2.961252743534441
  spread: 1.4440741491823064
  spread_alone: 0.08946633885724563
  partner: shape_factor.soleus_r
  cma_sd: 0.022668321315170437
  undetermined: true
- name: strength.gastrocnemii
  value: 0.7371972535180737
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 22.587039014435305
  spread: 0.4133504476571677
  spread_alone: 0.032394236800614144
  partner: null
  cma_sd: 0.015653135835970975
  undetermined: true
- name: strength.rectus_femoris
  value: 1.0478883197753956
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 0.9924269728155936
  spread: 1.8629779583447488
  spread_alone: 0.15454256777135028
  partner: shape_factor.rect_fem_r
  cma_sd: 0.027932829430634853
  undetermined: true
- name: strength.vasti
  value: 0.500349834691235
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: lower
  curvature: 1.6310696693129345
  spread: 0.9197468572002541
  spread_alone: 0.12054831593128332
  partner: null
  cma_sd: 0.023927904274415004
  undetermined: true
- name: strength.hamstrings
  value: 0.9976506807708666
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 3.3216146205569426
  spread: 1.5705762310092937
  spread_alone: 0.08447394602608838
  partner: null
  cma_sd: 0.025494124420262585
  undetermined: true
- name: shape_factor.tib_ant_r
  value: -0.8020692004116516
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.09893123404837165
  spread: 4.956491668786241
  spread_alone: 0.4894751975565481
  partner: strength.dorsiflexors
  cma_sd: 0.033756292102640785
  undetermined: true
- name: shape_factor.soleus_r
  value: -2.9306869742367145
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 1.9574297203337057
  spread: 1.7423427070342556
  spread_alone: 0.11004094580616004
  partner: strength.soleus
  cma_sd: 0.0292421285668098
  undetermined: true
- name: shape_factor.med_gas_r
  value: -2.7495695633642314
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 1.7558693707762507
  spread: 0.7553206137374189
  spread_alone: 0.1161853316445388
  partner: null
  cma_sd: 0.02700349897340417
  undetermined: true
- name: shape_factor.lat_gas_r
  value: -0.2952530568814886
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.04603530120770072
  spread: 2.823830996383002
  spread_alone: 0.717549570815396
  partner: null
  cma_sd: 0.036996918042659324
  undetermined: true
- name: shape_factor.rect_fem_r
  value: -1.9962179853815534
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.6334763068878092
  spread: 1.791662492569657
  spread_alone: 0.19343373402444466
  partner: strength.rectus_femoris
  cma_sd: 0.02786812089519294
  undetermined: true
- name: shape_factor.vas_med_r
  value: -0.06188654773853752
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.11669632581248514
  spread: 3.0360822495963236
  spread_alone: 0.450680546532893
  partner: null
  cma_sd: 0.03223988559985427
  undetermined: true
- name: shape_factor.vas_int_r
  value: -0.008555527216085768
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.07061155379393505
  spread: 4.433585391951314
  spread_alone: 0.579374690467497
  partner: null
  cma_sd: 0.028699884845515077
  undetermined: true
- name: shape_factor.vas_lat_r
  value: -0.046893305290885756
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.08130019796830468
  spread: 1.6105443249451183
  spread_alone: 0.53994758366819
  partner: null
  cma_sd: 0.02854640830956647
  undetermined: true
- name: shape_factor.bifemlh_r
  value: -1.7458623459782174
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.3710341510413333
  spread: 2.4691799525161797
  spread_alone: 0.25274959069957587
  partner: null
  cma_sd: 0.03395247663857556
  undetermined: true
- name: shape_factor.semimem_r
  value: -0.0010210473294285372
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 1.2449697539401074
  spread: 1.701871102962499
  spread_alone: 0.1379805917906862
  partner: null
  cma_sd: 0.025748606026696784
  undetermined: true
- name: shape_factor.bifemsh_r
  value: -0.008129628913902565
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.21881677258679916
  spread: 2.407578645821314
  spread_alone: 0.3291221409551129
  partner: null
  cma_sd: 0.030967952343977985
  undetermined: true
- name: tendon_slack_length.tib_ant_r
  value: 0.994741629462459
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.003568660301156276
  spread: 9.928803963755577
  spread_alone: 2.577180274971274
  partner: null
  cma_sd: 0.02991763210834646
  undetermined: true
- name: tendon_slack_length.soleus_r
  value: 0.997918748272246
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.25936135321812326
  spread: 1.1030884790768332
  spread_alone: 0.30230461126558994
  partner: null
  cma_sd: 0.02869482175347958
  undetermined: true
- name: tendon_slack_length.med_gas_r
  value: 1.0164171674547053
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 1.4847261202097084
  spread: 1.4306845541077406
  spread_alone: 0.12634970406694448
  partner: null
  cma_sd: 0.028534047208946308
  undetermined: true
- name: tendon_slack_length.lat_gas_r
  value: 0.9500018433266857
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 2.4575043090821165
  spread: 1.2731343294822839
  spread_alone: 0.0982087672226126
  partner: optimal_fiber_length.lat_gas_r
  cma_sd: 0.025112547931733682
  undetermined: true
- name: tendon_slack_length.rect_fem_r
  value: 0.9956120633112635
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 1.3212888753354608
  spread: 2.121761205441992
  spread_alone: 0.13393636691691113
  partner: optimal_fiber_length.rect_fem_r
  cma_sd: 0.025493906926568003
  undetermined: true
- name: tendon_slack_length.vas_med_r
  value: 1.0207911704589998
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.004874062672009783
  spread: 9.085170365346801
  spread_alone: 2.205219626070849
  partner: null
  cma_sd: 0.030523583335508978
  undetermined: true
- name: tendon_slack_length.vas_int_r
  value: 1.0380499142239228
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.0060444137959550035
  spread: 5.556891293065898
  spread_alone: 1.9802513109631246
  partner: null
  cma_sd: 0.02896381982622593
  undetermined: true
- name: tendon_slack_length.vas_lat_r
  value: 1.030384396057477
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.01203114621536873
  spread: 3.5328352695524137
  spread_alone: 1.4036017503626521
  partner: null
  cma_sd: 0.029608719730176185
  undetermined: true
- name: tendon_slack_length.bifemlh_r
  value: 0.9500787437151702
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 0.1623335605307639
  spread: 2.2408277870190134
  spread_alone: 0.38211426096875584
  partner: null
  cma_sd: 0.028517486460099044
  undetermined: true
- name: tendon_slack_length.semimem_r
  value: 0.9975106584751131
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.10103134174070143
  spread: 1.9470955860943755
  spread_alone: 0.4843611963650018
  partner: null
  cma_sd: 0.03291353197489477
  undetermined: true
- name: tendon_slack_length.bifemsh_r
  value: 0.9770375509790847
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 3.01909309936526e-05
  spread: 9.998491731516532
  spread_alone: 28.01942062045479
  partner: null
  cma_sd: 0.03231247618390461
  undetermined: true
- name: optimal_fiber_length.tib_ant_r
  value: 1.0013104214660307
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00010505986141926903
  spread: 9.979347186214797
  spread_alone: 15.020313309958864
  partner: null
  cma_sd: 0.0321947284640878
  undetermined: true
- name: optimal_fiber_length.soleus_r
  value: 1.0023519196508153
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0022625273904330412
  spread: 9.621920542544704
  spread_alone: 3.236685340175403
  partner: null
  cma_sd: 0.028876530686553572
  undetermined: true
- name: optimal_fiber_length.med_gas_r
  value: 0.9910890213062464
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00499942309368289
  spread: 8.362631698740373
  spread_alone: 2.177396184446365
  partner: null
  cma_sd: 0.03056143991320423
  undetermined: true
- name: optimal_fiber_length.lat_gas_r
  value: 0.976562488352248
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.03381179821705128
  spread: 9.908266484209127
  spread_alone: 0.8372656408595988
  partner: tendon_slack_length.lat_gas_r
  cma_sd: 0.029444425342561472
  undetermined: true
- name: optimal_fiber_length.rect_fem_r
  value: 1.0127973601147469
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.06481429572978688
  spread: 9.691741046271295
  spread_alone: 0.6047306772145478
  partner: tendon_slack_length.rect_fem_r
  cma_sd: 0.03081852241126912
  undetermined: true
- name: optimal_fiber_length.vas_med_r
  value: 1.0110802933943586
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.005340173446173311
  spread: 2.6613512659795977
  spread_alone: 2.1067825963207523
  partner: null
  cma_sd: 0.03223835171103402
  undetermined: true
- name: optimal_fiber_length.vas_int_r
  value: 1.0059231133548276
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.003026710885867924
  spread: 3.5593647064958245
  spread_alone: 2.798413802416848
  partner: null
  cma_sd: 0.03020626351212261
  undetermined: true
- name: optimal_fiber_length.vas_lat_r
  value: 1.0056478711098251
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.007498897342057259
  spread: 2.315634842921238
  spread_alone: 1.777864669030982
  partner: null
  cma_sd: 0.028440320291860326
  undetermined: true
- name: optimal_fiber_length.bifemlh_r
  value: 0.9765629042858438
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00560263321747886
  spread: 9.822310955431327
  spread_alone: 2.0568437796422985
  partner: null
  cma_sd: 0.0331962910853416
  undetermined: true
- name: optimal_fiber_length.semimem_r
  value: 1.001749205587824
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00033106841658221155
  spread: 9.912814759968176
  spread_alone: 8.461327942907484
  partner: null
  cma_sd: 0.029375396215307124
  undetermined: true
- name: optimal_fiber_length.bifemsh_r
  value: 0.9974999481829917
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 2.6888789964629854e-05
  spread: 9.996121921074078
  spread_alone: 29.690107780406212
  partner: null
  cma_sd: 0.030059053206555424
  undetermined: true
- name: delay
  value: 0.1682994468713388
  bounds:
  - 0.0
  - 0.25
  prior: 0.1
  at_bound: null
  curvature: 75.00652848813036
  spread: 0.03261366723840651
  spread_alone: 0.01777656604737108
  partner: null
  cma_sd: 0.009466088850759858
  undetermined: false
seconds_by_stage:
  cross_validation: 23.04
  calibration: 34.29
  identifiability: 0.31
