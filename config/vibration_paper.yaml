# The paper's vibration feature set (Wurm et al. 2009, Sec. V-A, eq. 6): 128-sample windows of
# z-acceleration, |F_0..F_31| of a 128-point FFT (raw magnitudes, no detrend, no taper), plus
# the mean forward velocity v_t and the mean rotational velocity v_r over the window.
preset: paper
window: 128
hop: 64            # our choice (the paper is silent): 50 % overlap
bins: 32
detrend: false
taper: none
scaling: raw
accel_z: true
accel_x: false
accel_y: false
gyro_x: false
gyro_y: false
bands: 0
stats: false
velocity: true
abs_velocity: false
imu_rate: 0        # learnt from the stream
