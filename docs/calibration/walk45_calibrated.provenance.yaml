command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk45@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk36 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk45_calibrated.yaml
date: '2026-12-24T06:19:20+00:00'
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
tasks:
  test/data/ceinms/data/walk45:
    windows: 4
    weight_per_window: 1.0
validation:
- test/data/ceinms/data/walk36
dofs:
- ankle_angle_r
- knee_angle_r
objective: 1.3750706027464041
data_objective: 1.3288688805155382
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
    - walk45 8-10.5 s
    - walk45 22-24.5 s
    - walk45 36-38.5 s
    - walk45 50-52.5 s
    generations: 30
    held_out_objective:
      0.0:
      - 0.56736
      - 0.441313
      - 0.43774
      - 0.403788
      0.01:
      - 0.52088
      - 0.452447
      - 0.425797
      - 0.426762
      0.1:
      - 0.505486
      - 0.49328
      - 0.454239
      - 0.429997
      1.0:
      - 0.637377
      - 0.557635
      - 0.501675
      - 0.552882
    chosen: 0.01
optimiser: cma
seed: 1
generations: 300
evaluations: 4800
seconds: 34.67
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
  widened_beyond_defaults: {}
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
  delay_s: 0.15337938660396963
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -1.35820933512603
    soleus_r: -2.984049930279254
    med_gas_r: -0.41650152726441103
    lat_gas_r: -0.4380747065864461
    rect_fem_r: -2.044460892556251
    vas_med_r: -0.004481120855717169
    vas_int_r: -0.01178861535157072
    vas_lat_r: -0.34285072498372937
    bifemlh_r: -2.192213095680341
    semimem_r: -0.003964248130885473
    bifemsh_r: -0.4502570707950877
calibrated:
  strength.dorsiflexors: 0.5028950810669988
  strength.soleus: 1.103049712990388
  strength.gastrocnemii: 1.4999233801215865
  strength.rectus_femoris: 1.2684502680427185
  strength.vasti: 0.5015790690576656
  strength.hamstrings: 0.8383289850013853
  shape_factor.tib_ant_r: -1.35820933512603
  shape_factor.soleus_r: -2.984049930279254
  shape_factor.med_gas_r: -0.41650152726441103
  shape_factor.lat_gas_r: -0.4380747065864461
  shape_factor.rect_fem_r: -2.044460892556251
  shape_factor.vas_med_r: -0.004481120855717169
  shape_factor.vas_int_r: -0.01178861535157072
  shape_factor.vas_lat_r: -0.34285072498372937
  shape_factor.bifemlh_r: -2.192213095680341
  shape_factor.semimem_r: -0.003964248130885473
  shape_factor.bifemsh_r: -0.4502570707950877
  tendon_slack_length.tib_ant_r: 1.016247457245191
  tendon_slack_length.soleus_r: 1.0477773012716478
  tendon_slack_length.med_gas_r: 1.0499836942613119
  tendon_slack_length.lat_gas_r: 0.9504249864017408
  tendon_slack_length.rect_fem_r: 1.0036270860267704
  tendon_slack_length.vas_med_r: 1.0339997772695053
  tendon_slack_length.vas_int_r: 1.0314810845930278
  tendon_slack_length.vas_lat_r: 1.0143704722265237
  tendon_slack_length.bifemlh_r: 0.9513033062292736
  tendon_slack_length.semimem_r: 0.9584534741789523
  tendon_slack_length.bifemsh_r: 0.9940226643310172
  optimal_fiber_length.tib_ant_r: 0.9998445533289153
  optimal_fiber_length.soleus_r: 1.024116759229912
  optimal_fiber_length.med_gas_r: 0.9998976005126163
  optimal_fiber_length.lat_gas_r: 0.9803093307742684
  optimal_fiber_length.rect_fem_r: 1.022632790105031
  optimal_fiber_length.vas_med_r: 1.0248063678058905
  optimal_fiber_length.vas_int_r: 0.9987138152652512
  optimal_fiber_length.vas_lat_r: 0.9963421772419256
  optimal_fiber_length.bifemlh_r: 1.0027304931717886
  optimal_fiber_length.semimem_r: 0.9965667874909344
  optimal_fiber_length.bifemsh_r: 1.00860715460117
  delay: 0.15337938660396963
identifiability:
- name: strength.dorsiflexors
  value: 0.5028950810669988
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: lower
  curvature: 0.5098257612758101
  spread: 2.381528805441293
  spread_alone: 0.2271461748482463
  partner: shape_factor.tib_ant_r
  cma_sd: 0.04077589781220673
  undetermined: true
- name: strength.soleus
  value: 1.103049712990388
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 2.4659104616339698
  spread: 2.066821623692783
  spread_alone: 0.10328271941891931
  partner: shape_factor.soleus_r
  cma_sd: 0.03326270163936615
  undetermined: true
- name: strength.gastrocnemii
  value: 1.4999233801215865
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: upper
  curvature: 5.124788074465738
  spread: 1.6925653223288388
  spread_alone: 0.07164375837522585
  partner: null
  cma_sd: 0.03314093120575417
  undetermined: true
- name: strength.rectus_femoris
  value: 1.2684502680427185
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 1.8280693535565935
  spread: 2.825723599311726
  spread_alone: 0.11995544932896988
  partner: shape_factor.rect_fem_r
  cma_sd: 0.03489187463156944
  undetermined: true
- name: strength.vasti
  value: 0.5015790690576656
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: lower
  curvature: 3.3330855220838993
  spread: 1.2412263244502673
  spread_alone: 0.08883683700450447
  partner: null
  cma_sd: 0.02947298057710119
  undetermined: true
- name: strength.hamstrings
  value: 0.8383289850013853
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 3.487183979924226
  spread: 1.3324025542643776
  spread_alone: 0.08685181236430901
  partner: null
  cma_sd: 0.029551818768295275
  undetermined: true
- name: shape_factor.tib_ant_r
  value: -1.35820933512603
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.10381457986316042
  spread: 4.513140081020519
  spread_alone: 0.5033697818080993
  partner: strength.dorsiflexors
  cma_sd: 0.04414964034696001
  undetermined: true
- name: shape_factor.soleus_r
  value: -2.984049930279254
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: lower
  curvature: 1.5756455436015637
  spread: 2.1719415785639757
  spread_alone: 0.12920730055247506
  partner: strength.soleus
  cma_sd: 0.03859342929633167
  undetermined: true
- name: shape_factor.med_gas_r
  value: -0.41650152726441103
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 4.816822710402211
  spread: 1.108252742894157
  spread_alone: 0.07389856156945068
  partner: null
  cma_sd: 0.03367845903639073
  undetermined: true
- name: shape_factor.lat_gas_r
  value: -0.4380747065864461
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.14255599315000836
  spread: 1.6586596086230334
  spread_alone: 0.42955974494795524
  partner: null
  cma_sd: 0.03962328010328815
  undetermined: true
- name: shape_factor.rect_fem_r
  value: -2.044460892556251
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 2.185368229749689
  spread: 2.464972037540724
  spread_alone: 0.10971196745812085
  partner: strength.rectus_femoris
  cma_sd: 0.03750998538454086
  undetermined: true
- name: shape_factor.vas_med_r
  value: -0.004481120855717169
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.2461966054851891
  spread: 3.4990862816983896
  spread_alone: 0.3268701674715566
  partner: null
  cma_sd: 0.03970223673452235
  undetermined: true
- name: shape_factor.vas_int_r
  value: -0.01178861535157072
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.155766228802611
  spread: 2.9542444130316046
  spread_alone: 0.41094117950377806
  partner: null
  cma_sd: 0.03873896054688453
  undetermined: true
- name: shape_factor.vas_lat_r
  value: -0.34285072498372937
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.10678992086732156
  spread: 2.9182452574749576
  spread_alone: 0.496307894715403
  partner: null
  cma_sd: 0.042449423469207395
  undetermined: true
- name: shape_factor.bifemlh_r
  value: -2.192213095680341
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.2674215285900501
  spread: 3.439381895651816
  spread_alone: 0.3136303858945066
  partner: null
  cma_sd: 0.04116736136385514
  undetermined: true
- name: shape_factor.semimem_r
  value: -0.003964248130885473
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.6288207469467053
  spread: 1.1725322524277322
  spread_alone: 0.2045280533268038
  partner: null
  cma_sd: 0.03505837980927073
  undetermined: true
- name: shape_factor.bifemsh_r
  value: -0.4502570707950877
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.1470202252892729
  spread: 3.435750954626338
  spread_alone: 0.4229877342318036
  partner: null
  cma_sd: 0.04084373722742956
  undetermined: true
- name: tendon_slack_length.tib_ant_r
  value: 1.016247457245191
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.00907005068579836
  spread: 9.853501937168975
  spread_alone: 1.7029874946312467
  partner: null
  cma_sd: 0.04361140556737652
  undetermined: true
- name: tendon_slack_length.soleus_r
  value: 1.0477773012716478
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 1.0586134496093396
  spread: 1.122132219870618
  spread_alone: 0.15763317104947322
  partner: null
  cma_sd: 0.044565604321381055
  undetermined: true
- name: tendon_slack_length.med_gas_r
  value: 1.0499836942613119
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: upper
  curvature: 3.898790545494025
  spread: 1.3363777798481224
  spread_alone: 0.08213936928442366
  partner: null
  cma_sd: 0.0349551836218739
  undetermined: true
- name: tendon_slack_length.lat_gas_r
  value: 0.9504249864017408
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 7.931499223440186
  spread: 1.227797476062819
  spread_alone: 0.0575888853682826
  partner: optimal_fiber_length.lat_gas_r
  cma_sd: 0.030588729852587548
  undetermined: true
- name: tendon_slack_length.rect_fem_r
  value: 1.0036270860267704
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.9147524410907528
  spread: 1.6908207428406046
  spread_alone: 0.16957605486528182
  partner: null
  cma_sd: 0.033700738886006415
  undetermined: true
- name: tendon_slack_length.vas_med_r
  value: 1.0339997772695053
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.006447927615864749
  spread: 9.850696093886052
  spread_alone: 2.019790099866913
  partner: null
  cma_sd: 0.04173628387589378
  undetermined: true
- name: tendon_slack_length.vas_int_r
  value: 1.0314810845930278
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.008257489299883585
  spread: 4.440378554203506
  spread_alone: 1.7848112966412442
  partner: null
  cma_sd: 0.043969359999760094
  undetermined: true
- name: tendon_slack_length.vas_lat_r
  value: 1.0143704722265237
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.014838482660344862
  spread: 3.671632049825777
  spread_alone: 1.3314399047561496
  partner: null
  cma_sd: 0.041968004944108635
  undetermined: true
- name: tendon_slack_length.bifemlh_r
  value: 0.9513033062292736
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.04010220912063493
  spread: 3.0921923087797225
  spread_alone: 0.8099014326321876
  partner: null
  cma_sd: 0.040455802555239444
  undetermined: true
- name: tendon_slack_length.semimem_r
  value: 0.9584534741789523
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.13780465075908377
  spread: 2.142459285389463
  spread_alone: 0.4369023477761593
  partner: null
  cma_sd: 0.04395971111698956
  undetermined: true
- name: tendon_slack_length.bifemsh_r
  value: 0.9940226643310172
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 3.790301598696692e-05
  spread: 9.998611853788198
  spread_alone: 26.343861323535716
  partner: null
  cma_sd: 0.03792234393657554
  undetermined: true
- name: optimal_fiber_length.tib_ant_r
  value: 0.9998445533289153
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00020480688949530947
  spread: 9.975528949120699
  spread_alone: 11.33297772044941
  partner: null
  cma_sd: 0.04004508927542981
  undetermined: true
- name: optimal_fiber_length.soleus_r
  value: 1.024116759229912
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.003883958418573622
  spread: 9.550301364359214
  spread_alone: 2.602429839976105
  partner: null
  cma_sd: 0.046590320344530145
  undetermined: true
- name: optimal_fiber_length.med_gas_r
  value: 0.9998976005126163
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.010014614378586174
  spread: 8.590214541757133
  spread_alone: 1.620687193337866
  partner: null
  cma_sd: 0.04098965564630266
  undetermined: true
- name: optimal_fiber_length.lat_gas_r
  value: 0.9803093307742684
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.1119075689886282
  spread: 9.768486872934323
  spread_alone: 0.48482676271738234
  partner: tendon_slack_length.lat_gas_r
  cma_sd: 0.04315030029268296
  undetermined: true
- name: optimal_fiber_length.rect_fem_r
  value: 1.022632790105031
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.04375060386105188
  spread: 8.528400057243392
  spread_alone: 0.7753973100148432
  partner: null
  cma_sd: 0.037994756660364254
  undetermined: true
- name: optimal_fiber_length.vas_med_r
  value: 1.0248063678058905
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: upper
  curvature: 0.00047748428771785217
  spread: 9.943433894424832
  spread_alone: 7.422270421996078
  partner: null
  cma_sd: 0.04135393765777645
  undetermined: true
- name: optimal_fiber_length.vas_int_r
  value: 0.9987138152652512
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.004888840722719215
  spread: 2.7256151998928844
  spread_alone: 2.3196014509394782
  partner: null
  cma_sd: 0.04839794030859121
  undetermined: true
- name: optimal_fiber_length.vas_lat_r
  value: 0.9963421772419256
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.002516894981516217
  spread: 4.092368560569944
  spread_alone: 3.2328367058293352
  partner: null
  cma_sd: 0.04240222292658781
  undetermined: true
- name: optimal_fiber_length.bifemlh_r
  value: 1.0027304931717886
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0012421334683963472
  spread: 9.835381968990161
  spread_alone: 4.601847091856549
  partner: null
  cma_sd: 0.04069060860535482
  undetermined: true
- name: optimal_fiber_length.semimem_r
  value: 0.9965667874909344
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0015705847223370412
  spread: 9.91464582793381
  spread_alone: 4.092471197635537
  partner: null
  cma_sd: 0.0424545821185626
  undetermined: true
- name: optimal_fiber_length.bifemsh_r
  value: 1.00860715460117
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 2.7534113098172396e-05
  spread: 9.997987561689675
  spread_alone: 30.908702176734923
  partner: null
  cma_sd: 0.03905898088437858
  undetermined: true
- name: delay
  value: 0.15337938660396963
  bounds:
  - 0.0
  - 0.25
  prior: 0.1
  at_bound: null
  curvature: 91.32619595071205
  spread: 0.032282813862000374
  spread_alone: 0.01697143760466304
  partner: null
  cma_sd: 0.01096672646708904
  undetermined: false
seconds_by_stage:
  cross_validation: 23.63
  calibration: 34.67
  identifiability: 0.33
