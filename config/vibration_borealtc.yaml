# Richer vibration features for the real Husky data (BorealTC, 100 Hz IMU): the spectra of all
# three accelerations and of the roll and pitch rates, log-scaled after mean removal, plus per
# signal log std and log mean |difference|, and |v_t|, |v_r|. Chosen by 3-fold run-grouped CV
# on the TRAINING runs only (evaluate_borealtc --select); the table is in docs/vibration.md.
preset: paper
window: 128
hop: 64
bins: 32
detrend: true
taper: none
scaling: log
accel_z: true
accel_x: true
accel_y: true
gyro_x: true
gyro_y: true
bands: 0
stats: true
velocity: true
abs_velocity: true
imu_rate: 100
