command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk36@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk45 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk36_calibrated.yaml
date: '2026-12-25T10:28:24+00:00'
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
objective: 1.2190034045491405
data_objective: 1.1764353859643304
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
seconds: 71.35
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
  delay_s: 0.17092971211832372
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -0.24553742624292685
    soleus_r: -2.9973567708823423
    med_gas_r: -2.8222547653870995
    lat_gas_r: -0.001081051032583158
    rect_fem_r: -1.9635649632190622
    vas_med_r: -0.047053368349976754
    vas_int_r: -0.10625343157397937
    vas_lat_r: -0.04120535099936218
    bifemlh_r: -1.0203438332886647
    semimem_r: -0.0060859621431941235
    bifemsh_r: -0.2830903485359504
calibrated:
  strength.dorsiflexors: 0.5016846085729881
  strength.soleus: 1.2120859359365008
  strength.gastrocnemii: 0.7371117825854369
  strength.rectus_femoris: 0.9785757965080171
  strength.vasti: 0.5591916293078761
  strength.hamstrings: 1.049333634049722
  shape_factor.tib_ant_r: -0.24553742624292685
  shape_factor.soleus_r: -2.9973567708823423
  shape_factor.med_gas_r: -2.8222547653870995
  shape_factor.lat_gas_r: -0.001081051032583158
  shape_factor.rect_fem_r: -1.9635649632190622
  shape_factor.vas_med_r: -0.047053368349976754
  shape_factor.vas_int_r: -0.10625343157397937
  shape_factor.vas_lat_r: -0.04120535099936218
  shape_factor.bifemlh_r: -1.0203438332886647
  shape_factor.semimem_r: -0.0060859621431941235
  shape_factor.bifemsh_r: -0.2830903485359504
  tendon_slack_length.tib_ant_r: 0.9977477965712062
  tendon_slack_length.soleus_r: 1.0368436656478894
  tendon_slack_length.med_gas_r: 1.0119249110736857
  tendon_slack_length.lat_gas_r: 0.9501246947812234
  tendon_slack_length.rect_fem_r: 1.00113389976676
  tendon_slack_length.vas_med_r: 1.0418382877413388
  tendon_slack_length.vas_int_r: 1.0232273807736907
  tendon_slack_length.vas_lat_r: 1.0405142298029828
  tendon_slack_length.bifemlh_r: 0.950000120070709
  tendon_slack_length.semimem_r: 0.9979631941248736
  tendon_slack_length.bifemsh_r: 0.9783704261076096
  optimal_fiber_length.tib_ant_r: 1.0217969485880747
  optimal_fiber_length.soleus_r: 0.9951249410461664
  optimal_fiber_length.med_gas_r: 0.9956968339337465
  optimal_fiber_length.lat_gas_r: 0.9786540435796861
  optimal_fiber_length.rect_fem_r: 1.0087629959168476
  optimal_fiber_length.vas_med_r: 1.0113950960251088
  optimal_fiber_length.vas_int_r: 1.0068117519244455
  optimal_fiber_length.vas_lat_r: 1.0068790931180378
  optimal_fiber_length.bifemlh_r: 0.9750020463948277
  optimal_fiber_length.semimem_r: 0.9935791291016931
  optimal_fiber_length.bifemsh_r: 0.9879512872906123
  delay: 0.17092971211832372
identifiability:
- name: strength.dorsiflexors
  value: 0.5016846085729881
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: lower
  curvature: 0.15340079146203406
  spread: 3.8797638520034248
  spread_alone: 0.3890989019456668
  partner: shape_factor.tib_ant_r
  cma_sd: 0.03324439449479307
  undetermined: true
- name: strength.soleus
  value: 1.2120859359365008
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 2.357696624995606
  spread: 1.8965426492171003
  spread_alone: 0.09924984666352356
  partner: shape_factor.soleus_r
  cma_sd: 0.029135804274762898
  undetermined: true
- name: strength.gastrocnemii
  value: 0.7371117825854369
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 22.90892230301076
  spread: 0.3685844001144442
  spread_alone: 0.03183988391880989
  partner: null
  cma_sd: 0.019555816711882144
  undetermined: true
- name: strength.rectus_femoris
  value: 0.9785757965080171
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 0.9256530882423005
  spread: 1.8789693792801685
  spread_alone: 0.15839799433603835
  partner: shape_factor.rect_fem_r
  cma_sd: 0.03369742566221792
  undetermined: true
- name: strength.vasti
  value: 0.5591916293078761
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 1.583089443886031
  spread: 1.0360708193376247
  spread_alone: 0.1211214548932241
  partner: null
  cma_sd: 0.02951753113613718
  undetermined: true
- name: strength.hamstrings
  value: 1.049333634049722
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 2.9302266190990793
  spread: 1.5995230425793558
  spread_alone: 0.08902729965831892
  partner: null
  cma_sd: 0.029422387774494883
  undetermined: true
- name: shape_factor.tib_ant_r
  value: -0.24553742624292685
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.05327458163475865
  spread: 6.866129363524953
  spread_alone: 0.6602581663245733
  partner: strength.dorsiflexors
  cma_sd: 0.04313479199916439
  undetermined: true
- name: shape_factor.soleus_r
  value: -2.9973567708823423
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: lower
  curvature: 1.7947318888266675
  spread: 1.7516572183513863
  spread_alone: 0.1137559222301926
  partner: strength.soleus
  cma_sd: 0.033317577614073474
  undetermined: true
- name: shape_factor.med_gas_r
  value: -2.8222547653870995
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 1.772393288476568
  spread: 0.7162450576482569
  spread_alone: 0.11447054669821485
  partner: null
  cma_sd: 0.03379145780688305
  undetermined: true
- name: shape_factor.lat_gas_r
  value: -0.001081051032583158
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.040172835356479586
  spread: 3.059455090956257
  spread_alone: 0.760339517621962
  partner: null
  cma_sd: 0.04589717129864752
  undetermined: true
- name: shape_factor.rect_fem_r
  value: -1.9635649632190622
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.5417265289401643
  spread: 1.9190454475699108
  spread_alone: 0.20705406125796938
  partner: strength.rectus_femoris
  cma_sd: 0.033802777913437713
  undetermined: true
- name: shape_factor.vas_med_r
  value: -0.047053368349976754
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.12871838169685718
  spread: 3.3195617873961525
  spread_alone: 0.4247696903481159
  partner: null
  cma_sd: 0.03882965346209685
  undetermined: true
- name: shape_factor.vas_int_r
  value: -0.10625343157397937
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.09813358634270959
  spread: 4.679120993217217
  spread_alone: 0.4864799771982892
  partner: null
  cma_sd: 0.03522488992996767
  undetermined: true
- name: shape_factor.vas_lat_r
  value: -0.04120535099936218
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.08907428022232597
  spread: 2.3215372060918518
  spread_alone: 0.5106197922076929
  partner: null
  cma_sd: 0.03511779029873952
  undetermined: true
- name: shape_factor.bifemlh_r
  value: -1.0203438332886647
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.3026361520736374
  spread: 2.2492956153264543
  spread_alone: 0.27702145256945176
  partner: null
  cma_sd: 0.033360231900326394
  undetermined: true
- name: shape_factor.semimem_r
  value: -0.0060859621431941235
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 1.3573988303851416
  spread: 1.5464174756912024
  spread_alone: 0.13080371239399594
  partner: null
  cma_sd: 0.03163344525929989
  undetermined: true
- name: shape_factor.bifemsh_r
  value: -0.2830903485359504
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.2696324683548819
  spread: 2.259476268017843
  spread_alone: 0.29348621791277185
  partner: null
  cma_sd: 0.037281959245922085
  undetermined: true
- name: tendon_slack_length.tib_ant_r
  value: 0.9977477965712062
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.0017188564031983397
  spread: 9.95589937609566
  spread_alone: 3.675818059968777
  partner: null
  cma_sd: 0.038195681384190536
  undetermined: true
- name: tendon_slack_length.soleus_r
  value: 1.0368436656478894
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.9043390816172534
  spread: 1.353010568371858
  spread_alone: 0.16025373325443845
  partner: null
  cma_sd: 0.04318153600515155
  undetermined: true
- name: tendon_slack_length.med_gas_r
  value: 1.0119249110736857
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 1.1360464660513716
  spread: 1.3745751426999
  spread_alone: 0.1429801531280656
  partner: null
  cma_sd: 0.034185338653176335
  undetermined: true
- name: tendon_slack_length.lat_gas_r
  value: 0.9501246947812234
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 2.3981014112820254
  spread: 1.2794838055451636
  spread_alone: 0.0984101815581743
  partner: optimal_fiber_length.lat_gas_r
  cma_sd: 0.03071209951714171
  undetermined: true
- name: tendon_slack_length.rect_fem_r
  value: 1.00113389976676
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 1.0223049599446725
  spread: 2.1244988959149707
  spread_alone: 0.1507244026805071
  partner: optimal_fiber_length.rect_fem_r
  cma_sd: 0.03121504929317388
  undetermined: true
- name: tendon_slack_length.vas_med_r
  value: 1.0418382877413388
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.004440329796492716
  spread: 8.864344391141552
  spread_alone: 2.2870001418687758
  partner: null
  cma_sd: 0.039752349567389246
  undetermined: true
- name: tendon_slack_length.vas_int_r
  value: 1.0232273807736907
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.01241758279474112
  spread: 2.388511109069532
  spread_alone: 1.367587974194342
  partner: null
  cma_sd: 0.03600115838329459
  undetermined: true
- name: tendon_slack_length.vas_lat_r
  value: 1.0405142298029828
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.013533400759773384
  spread: 2.253612712335594
  spread_alone: 1.3099970994792207
  partner: null
  cma_sd: 0.037262716781312835
  undetermined: true
- name: tendon_slack_length.bifemlh_r
  value: 0.950000120070709
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 0.21634971779002798
  spread: 2.238816994060909
  spread_alone: 0.3276390355496824
  partner: null
  cma_sd: 0.03447237811153797
  undetermined: true
- name: tendon_slack_length.semimem_r
  value: 0.9979631941248736
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.11163673993228468
  spread: 1.8092580321428897
  spread_alone: 0.45611067063418154
  partner: null
  cma_sd: 0.039600984712317065
  undetermined: true
- name: tendon_slack_length.bifemsh_r
  value: 0.9783704261076096
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 4.1292538658426115e-05
  spread: 9.998045523319455
  spread_alone: 23.715812786533988
  partner: null
  cma_sd: 0.04016633004908889
  undetermined: true
- name: optimal_fiber_length.tib_ant_r
  value: 1.0217969485880747
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 4.78627626100092e-05
  spread: 9.990076572263456
  spread_alone: 22.02799271926059
  partner: null
  cma_sd: 0.04070722140239969
  undetermined: true
- name: optimal_fiber_length.soleus_r
  value: 0.9951249410461664
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0042500146419208835
  spread: 9.694731887470564
  spread_alone: 2.3376451794711723
  partner: null
  cma_sd: 0.0352712674607266
  undetermined: true
- name: optimal_fiber_length.med_gas_r
  value: 0.9956968339337465
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.003977382000466418
  spread: 8.060426976166436
  spread_alone: 2.41643519962404
  partner: null
  cma_sd: 0.035967149191367856
  undetermined: true
- name: optimal_fiber_length.lat_gas_r
  value: 0.9786540435796861
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.03363154022201104
  spread: 9.907382299316657
  spread_alone: 0.8309988577176571
  partner: tendon_slack_length.lat_gas_r
  cma_sd: 0.038894972393795635
  undetermined: true
- name: optimal_fiber_length.rect_fem_r
  value: 1.0087629959168476
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.049505770689878006
  spread: 9.73177325442047
  spread_alone: 0.6849295326702673
  partner: tendon_slack_length.rect_fem_r
  cma_sd: 0.03950715579086647
  undetermined: true
- name: optimal_fiber_length.vas_med_r
  value: 1.0113950960251088
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.005664996155098823
  spread: 2.297343723435067
  spread_alone: 2.024762065783993
  partner: null
  cma_sd: 0.03689218217932099
  undetermined: true
- name: optimal_fiber_length.vas_int_r
  value: 1.0068117519244455
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.004592589112519217
  spread: 2.6864587266845876
  spread_alone: 2.2487698474583113
  partner: null
  cma_sd: 0.037458483737184224
  undetermined: true
- name: optimal_fiber_length.vas_lat_r
  value: 1.0068790931180378
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.005734615310564747
  spread: 2.487669053506418
  spread_alone: 2.012434066412182
  partner: null
  cma_sd: 0.033570023412757034
  undetermined: true
- name: optimal_fiber_length.bifemlh_r
  value: 0.9750020463948277
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: lower
  curvature: 0.007845558738514826
  spread: 9.822712167296416
  spread_alone: 1.7205284813210666
  partner: null
  cma_sd: 0.0408645250845031
  undetermined: true
- name: optimal_fiber_length.semimem_r
  value: 0.9935791291016931
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00036073782650551005
  spread: 9.91683444371102
  spread_alone: 8.023760614994789
  partner: null
  cma_sd: 0.03697011573281624
  undetermined: true
- name: optimal_fiber_length.bifemsh_r
  value: 0.9879512872906123
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 3.818941842868197e-05
  spread: 9.995014504060267
  spread_alone: 24.660523008098785
  partner: null
  cma_sd: 0.03851909389496311
  undetermined: true
- name: delay
  value: 0.17092971211832372
  bounds:
  - 0.0
  - 0.25
  prior: 0.1
  at_bound: null
  curvature: 71.16655995955861
  spread: 0.03508608291043481
  spread_alone: 0.01806491068236657
  partner: null
  cma_sd: 0.011291655527848261
  undetermined: false
seconds_by_stage:
  cross_validation: 55.47
  calibration: 71.35
  identifiability: 0.58
