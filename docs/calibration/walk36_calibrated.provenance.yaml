command: muscle_calibrate --params-file config/ceinms_lowerlimb_r.yaml --trial test/data/ceinms/data/walk36@8-10.5,22-24.5,36-38.5,50-52.5
  --validate test/data/ceinms/data/walk45 --compare-subject test/data/ceinms/data/subjectCalibrated.xml
  --generations 60 --popsize 16 --seed 1 --workers 2 --output docs/calibration/walk36_calibrated.yaml
date: '2026-12-15T05:17:07+00:00'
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
objective: 1.736244260294678
optimiser: cma
seed: 1
generations: 60
evaluations: 960
seconds: 28.71
workers: 2
versions:
  python: 3.11.7
  numpy: 2.4.6
  scipy: 1.17.1
  cma: 4.6.0
  distributed: 2026.11.0
activation:
  delay_s: 0.17145599423168273
  C1: -0.5
  C2: -0.5
  shape_factor:
    tib_ant_r: -0.35113180173083336
    soleus_r: -2.242372864383473
    med_gas_r: -1.333457710811557
    lat_gas_r: -1.1778252567835668
    rect_fem_r: -1.644985096065337
    vas_med_r: -0.7107339100273955
    vas_int_r: -0.17103404572055103
    vas_lat_r: -0.20874430527380916
    bifemlh_r: -1.160679246745876
    semimem_r: -0.0023906668048585544
    bifemsh_r: -0.5683750559149523
calibrated:
  strength.dorsiflexors: 0.9043837917628923
  strength.soleus: 1.333440343329797
  strength.gastrocnemii: 0.6322396931134152
  strength.rectus_femoris: 0.936917809708847
  strength.vasti: 0.5133885137142713
  strength.hamstrings: 0.6482767191252408
  shape_factor.tib_ant_r: -0.35113180173083336
  shape_factor.soleus_r: -2.242372864383473
  shape_factor.med_gas_r: -1.333457710811557
  shape_factor.lat_gas_r: -1.1778252567835668
  shape_factor.rect_fem_r: -1.644985096065337
  shape_factor.vas_med_r: -0.7107339100273955
  shape_factor.vas_int_r: -0.17103404572055103
  shape_factor.vas_lat_r: -0.20874430527380916
  shape_factor.bifemlh_r: -1.160679246745876
  shape_factor.semimem_r: -0.0023906668048585544
  shape_factor.bifemsh_r: -0.5683750559149523
  tendon_slack_length.tib_ant_r: 0.9855182744414993
  tendon_slack_length.soleus_r: 1.0348087633137548
  tendon_slack_length.med_gas_r: 0.951979060652475
  tendon_slack_length.lat_gas_r: 0.9551361290219255
  tendon_slack_length.rect_fem_r: 1.02530694981497
  tendon_slack_length.vas_med_r: 0.9585958580167903
  tendon_slack_length.vas_int_r: 0.9772204773769756
  tendon_slack_length.vas_lat_r: 1.009113434257733
  tendon_slack_length.bifemlh_r: 1.0416202720020458
  tendon_slack_length.semimem_r: 0.9891127903157325
  tendon_slack_length.bifemsh_r: 0.9785127253063536
  optimal_fiber_length.tib_ant_r: 0.9981470769364893
  optimal_fiber_length.soleus_r: 1.0243809640841175
  optimal_fiber_length.med_gas_r: 0.9903188328384492
  optimal_fiber_length.lat_gas_r: 0.9942134082243881
  optimal_fiber_length.rect_fem_r: 1.0248996175873657
  optimal_fiber_length.vas_med_r: 1.005677849830873
  optimal_fiber_length.vas_int_r: 1.0136424590036888
  optimal_fiber_length.vas_lat_r: 0.9991563340551954
  optimal_fiber_length.bifemlh_r: 0.9961808827773662
  optimal_fiber_length.semimem_r: 1.0186251691641932
  optimal_fiber_length.bifemsh_r: 1.0167252494274017
  delay: 0.17145599423168273
