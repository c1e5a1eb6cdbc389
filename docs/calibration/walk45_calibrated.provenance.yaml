command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --geometry
  config/geometry/ceinms_gait2392_right_leg_ankle_knee.npz --trial test/data/ceinms/data/walk45@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk36 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 300 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk45_calibrated.yaml
date: '2026-12-25T10:30:34+00:00'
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
objective: 1.363274581920792
data_objective: 1.3150529918048506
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
seconds: 71.99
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
  delay_s: 0.15445640939909794
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -1.3547808827158956
    soleus_r: -2.9988148233209735
    med_gas_r: -0.24993791514305208
    lat_gas_r: -0.850826521831197
    rect_fem_r: -1.9314061437004673
    vas_med_r: -0.0015616793851762623
    vas_int_r: -0.00770246906014016
    vas_lat_r: -0.2505985928175094
    bifemlh_r: -2.125987913986667
    semimem_r: -0.0056606284191182965
    bifemsh_r: -0.16945974554486787
calibrated:
  strength.dorsiflexors: 0.5728096589267755
  strength.soleus: 1.1452931604598038
  strength.gastrocnemii: 1.4999019593157263
  strength.rectus_femoris: 1.2616565919342686
  strength.vasti: 0.5008476849278539
  strength.hamstrings: 0.8408227836858525
  shape_factor.tib_ant_r: -1.3547808827158956
  shape_factor.soleus_r: -2.9988148233209735
  shape_factor.med_gas_r: -0.24993791514305208
  shape_factor.lat_gas_r: -0.850826521831197
  shape_factor.rect_fem_r: -1.9314061437004673
  shape_factor.vas_med_r: -0.0015616793851762623
  shape_factor.vas_int_r: -0.00770246906014016
  shape_factor.vas_lat_r: -0.2505985928175094
  shape_factor.bifemlh_r: -2.125987913986667
  shape_factor.semimem_r: -0.0056606284191182965
  shape_factor.bifemsh_r: -0.16945974554486787
  tendon_slack_length.tib_ant_r: 1.0079888721965815
  tendon_slack_length.soleus_r: 1.049889947301776
  tendon_slack_length.med_gas_r: 1.0484691740262282
  tendon_slack_length.lat_gas_r: 0.9500013133946353
  tendon_slack_length.rect_fem_r: 1.0097703149521688
  tendon_slack_length.vas_med_r: 1.0418807917998087
  tendon_slack_length.vas_int_r: 1.0425624917103826
  tendon_slack_length.vas_lat_r: 1.0480362885763037
  tendon_slack_length.bifemlh_r: 0.950847539973168
  tendon_slack_length.semimem_r: 0.9511897623831881
  tendon_slack_length.bifemsh_r: 1.001710918300272
  optimal_fiber_length.tib_ant_r: 1.0074922075715262
  optimal_fiber_length.soleus_r: 1.0226297941065472
  optimal_fiber_length.med_gas_r: 0.9967237889947991
  optimal_fiber_length.lat_gas_r: 0.9765886118702914
  optimal_fiber_length.rect_fem_r: 1.006512164896261
  optimal_fiber_length.vas_med_r: 1.010232356549474
  optimal_fiber_length.vas_int_r: 0.9915886018243468
  optimal_fiber_length.vas_lat_r: 0.9828064460447803
  optimal_fiber_length.bifemlh_r: 0.9965080517810615
  optimal_fiber_length.semimem_r: 0.9989204044713321
  optimal_fiber_length.bifemsh_r: 1.0141307400343271
  delay: 0.15445640939909794
identifiability:
- name: strength.dorsiflexors
  value: 0.5728096589267755
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 0.5235666190001093
  spread: 2.4658702144642275
  spread_alone: 0.22310692936843007
  partner: shape_factor.tib_ant_r
  cma_sd: 0.033177758208288916
  undetermined: true
- name: strength.soleus
  value: 1.1452931604598038
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 2.413399774699588
  spread: 2.117093236678938
  spread_alone: 0.1039164734300421
  partner: shape_factor.soleus_r
  cma_sd: 0.02625366040104449
  undetermined: true
- name: strength.gastrocnemii
  value: 1.4999019593157263
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: upper
  curvature: 5.079944164958726
  spread: 1.7514225480686676
  spread_alone: 0.07162581296860253
  partner: null
  cma_sd: 0.026648828117689805
  undetermined: true
- name: strength.rectus_femoris
  value: 1.2616565919342686
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 1.7207521124023564
  spread: 2.7454907965944413
  spread_alone: 0.12306650810722636
  partner: shape_factor.rect_fem_r
  cma_sd: 0.029651742263696983
  undetermined: true
- name: strength.vasti
  value: 0.5008476849278539
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: lower
  curvature: 3.0389644197019385
  spread: 1.2737255641569984
  spread_alone: 0.09260538168600516
  partner: null
  cma_sd: 0.023786347840639405
  undetermined: true
- name: strength.hamstrings
  value: 0.8408227836858525
  bounds:
  - 0.5
  - 1.5
  prior: 1.0
  at_bound: null
  curvature: 3.3850933190265318
  spread: 1.3267202055318805
  spread_alone: 0.08774324885988172
  partner: null
  cma_sd: 0.02366889655521915
  undetermined: true
- name: shape_factor.tib_ant_r
  value: -1.3547808827158956
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.13905148462444877
  spread: 3.966247036320279
  spread_alone: 0.432923557666656
  partner: strength.dorsiflexors
  cma_sd: 0.03714801475795817
  undetermined: true
- name: shape_factor.soleus_r
  value: -2.9988148233209735
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: lower
  curvature: 1.6494613435315828
  spread: 2.132945819363313
  spread_alone: 0.12569788283230687
  partner: strength.soleus
  cma_sd: 0.030619420851109705
  undetermined: true
- name: shape_factor.med_gas_r
  value: -0.24993791514305208
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 4.813358242448094
  spread: 1.1094597791241188
  spread_alone: 0.07358256805505128
  partner: null
  cma_sd: 0.026266604529217433
  undetermined: true
- name: shape_factor.lat_gas_r
  value: -0.850826521831197
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.17205935361730723
  spread: 1.6269000975932084
  spread_alone: 0.3891884025802061
  partner: null
  cma_sd: 0.030839965028704668
  undetermined: true
- name: shape_factor.rect_fem_r
  value: -1.9314061437004673
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 2.117773072483568
  spread: 2.35296584928394
  spread_alone: 0.11093263342259412
  partner: strength.rectus_femoris
  cma_sd: 0.03098367958254532
  undetermined: true
- name: shape_factor.vas_med_r
  value: -0.0015616793851762623
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.24188397795457023
  spread: 3.3417752509446506
  spread_alone: 0.32824300709849147
  partner: null
  cma_sd: 0.03193383429567804
  undetermined: true
- name: shape_factor.vas_int_r
  value: -0.00770246906014016
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.14848959624260014
  spread: 3.466440616857513
  spread_alone: 0.4189392207777389
  partner: null
  cma_sd: 0.03004326458945606
  undetermined: true
- name: shape_factor.vas_lat_r
  value: -0.2505985928175094
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.08618202270469616
  spread: 2.958177724843717
  spread_alone: 0.5499088288143771
  partner: null
  cma_sd: 0.03236183091900834
  undetermined: true
- name: shape_factor.bifemlh_r
  value: -2.125987913986667
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.259226594380483
  spread: 3.3238263842820475
  spread_alone: 0.31707299626652413
  partner: null
  cma_sd: 0.032739134479231054
  undetermined: true
- name: shape_factor.semimem_r
  value: -0.0056606284191182965
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: upper
  curvature: 0.622595819097229
  spread: 1.1419524461822774
  spread_alone: 0.20459543237727623
  partner: null
  cma_sd: 0.029154935098096146
  undetermined: true
- name: shape_factor.bifemsh_r
  value: -0.16945974554486787
  bounds:
  - -2.999
  - -0.001
  prior: -0.5
  at_bound: null
  curvature: 0.1287147479036222
  spread: 3.4908474498357642
  spread_alone: 0.44997136630981804
  partner: null
  cma_sd: 0.0318321133692485
  undetermined: true
- name: tendon_slack_length.tib_ant_r
  value: 1.0079888721965815
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.01087404247333298
  spread: 9.819994831810956
  spread_alone: 1.5481160788322028
  partner: null
  cma_sd: 0.033461810681355036
  undetermined: true
- name: tendon_slack_length.soleus_r
  value: 1.049889947301776
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: upper
  curvature: 1.1915404506985658
  spread: 1.0653978719152835
  spread_alone: 0.147891985162016
  partner: null
  cma_sd: 0.035368766497493015
  undetermined: true
- name: tendon_slack_length.med_gas_r
  value: 1.0484691740262282
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 3.3109343820991866
  spread: 1.3912733561475212
  spread_alone: 0.08872045223866484
  partner: null
  cma_sd: 0.027711297226548175
  undetermined: true
- name: tendon_slack_length.lat_gas_r
  value: 0.9500013133946353
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 8.496767405598861
  spread: 1.215178078269788
  spread_alone: 0.05538245060789947
  partner: optimal_fiber_length.lat_gas_r
  cma_sd: 0.025294613424998055
  undetermined: true
- name: tendon_slack_length.rect_fem_r
  value: 1.0097703149521688
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.9557160768949433
  spread: 1.782127177240345
  spread_alone: 0.1651332726449986
  partner: optimal_fiber_length.rect_fem_r
  cma_sd: 0.027330044130237204
  undetermined: true
- name: tendon_slack_length.vas_med_r
  value: 1.0418807917998087
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.006671040893794332
  spread: 9.102525599194355
  spread_alone: 1.9765246379480192
  partner: null
  cma_sd: 0.03333032077475921
  undetermined: true
- name: tendon_slack_length.vas_int_r
  value: 1.0425624917103826
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.010358376533397298
  spread: 3.8033487556128707
  spread_alone: 1.5861826196398536
  partner: null
  cma_sd: 0.034502272683433144
  undetermined: true
- name: tendon_slack_length.vas_lat_r
  value: 1.0480362885763037
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.017126485130745134
  spread: 3.0585543565374205
  spread_alone: 1.2335731639578429
  partner: optimal_fiber_length.vas_lat_r
  cma_sd: 0.034605440081652214
  undetermined: true
- name: tendon_slack_length.bifemlh_r
  value: 0.950847539973168
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: lower
  curvature: 0.048000351269638954
  spread: 3.0242298180359555
  spread_alone: 0.7368461623773239
  partner: null
  cma_sd: 0.03267390791399833
  undetermined: true
- name: tendon_slack_length.semimem_r
  value: 0.9511897623831881
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 0.17412462487539757
  spread: 2.0329915556196747
  spread_alone: 0.38687345934353967
  partner: null
  cma_sd: 0.03784760881642289
  undetermined: true
- name: tendon_slack_length.bifemsh_r
  value: 1.001710918300272
  bounds:
  - 0.95
  - 1.05
  prior: 1.0
  at_bound: null
  curvature: 3.426194931064524e-05
  spread: 9.998489590189251
  spread_alone: 27.579919844919534
  partner: null
  cma_sd: 0.03303684167581048
  undetermined: true
- name: optimal_fiber_length.tib_ant_r
  value: 1.0074922075715262
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0002543150310588606
  spread: 9.971588124103192
  spread_alone: 10.123088159138941
  partner: null
  cma_sd: 0.033765973997379746
  undetermined: true
- name: optimal_fiber_length.soleus_r
  value: 1.0226297941065472
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.004215680949701964
  spread: 9.508723727828537
  spread_alone: 2.486366616999636
  partner: null
  cma_sd: 0.034799660992821974
  undetermined: true
- name: optimal_fiber_length.med_gas_r
  value: 0.9967237889947991
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00894439389328576
  spread: 8.700205580799821
  spread_alone: 1.7069609093097498
  partner: null
  cma_sd: 0.03434740777614987
  undetermined: true
- name: optimal_fiber_length.lat_gas_r
  value: 0.9765886118702914
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.11814262586312844
  spread: 9.736477648958545
  spread_alone: 0.4696731399384409
  partner: tendon_slack_length.lat_gas_r
  cma_sd: 0.03696910973143497
  undetermined: true
- name: optimal_fiber_length.rect_fem_r
  value: 1.006512164896261
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.04500612771503572
  spread: 8.788033045782516
  spread_alone: 0.7609624198290302
  partner: tendon_slack_length.rect_fem_r
  cma_sd: 0.030006282478291534
  undetermined: true
- name: optimal_fiber_length.vas_med_r
  value: 1.010232356549474
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0006447373195663039
  spread: 9.44060629149418
  spread_alone: 6.357811229585686
  partner: null
  cma_sd: 0.03523376978677567
  undetermined: true
- name: optimal_fiber_length.vas_int_r
  value: 0.9915886018243468
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.004065326726495152
  spread: 3.4737538296194166
  spread_alone: 2.531927735444192
  partner: null
  cma_sd: 0.038180655183502735
  undetermined: true
- name: optimal_fiber_length.vas_lat_r
  value: 0.9828064460447803
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.00438782601920651
  spread: 5.731352513528213
  spread_alone: 2.4371055248032065
  partner: tendon_slack_length.vas_lat_r
  cma_sd: 0.03202385427617578
  undetermined: true
- name: optimal_fiber_length.bifemlh_r
  value: 0.9965080517810615
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0015432172033094328
  spread: 9.82510450313233
  spread_alone: 4.109467079866366
  partner: null
  cma_sd: 0.03248070521917099
  undetermined: true
- name: optimal_fiber_length.semimem_r
  value: 0.9989204044713321
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 0.0024448602569294444
  spread: 9.895988485273696
  spread_alone: 3.264916008812959
  partner: null
  cma_sd: 0.03505362062365632
  undetermined: true
- name: optimal_fiber_length.bifemsh_r
  value: 1.0141307400343271
  bounds:
  - 0.975
  - 1.025
  prior: 1.0
  at_bound: null
  curvature: 2.3500943487124804e-05
  spread: 9.998145224291394
  spread_alone: 33.30093171889241
  partner: null
  cma_sd: 0.03132510445095253
  undetermined: true
- name: delay
  value: 0.15445640939909794
  bounds:
  - 0.0
  - 0.25
  prior: 0.1
  at_bound: null
  curvature: 88.60325287715298
  spread: 0.03210921904952233
  spread_alone: 0.01715039790746836
  partner: null
  cma_sd: 0.00879389662633136
  undetermined: false
seconds_by_stage:
  cross_validation: 48.75
  calibration: 71.99
  identifiability: 1.09
