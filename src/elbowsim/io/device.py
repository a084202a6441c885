"""Facts of the Shimmer3 hardware that the reader, the EMG chain and the simulator share.

Sources: Shimmer's ExG user guide (ADS1292R front end, reference 2.42 V, programmable gains) and the Shimmer3
clock (a 32768 Hz crystal: every sampling rate is 32768/N Hz).
"""

SHIMMER_CLOCK_HZ = 32768.0
# ADS1292R programmable gains and reference voltage: full scale is EXG_VREF_MV / gain.
EXG_GAINS = (1, 2, 3, 4, 6, 8, 12)
EXG_VREF_MV = 2420.0
# Largest positive ADC count: 24-bit two's complement, and the 16-bit mode, which keeps the top 16 bits
# (Shimmer's own calibration divides by 2^15 - 1 there).
EXG_FULL_SCALE = {24: 2**23 - 1, 16: 2**15 - 1}
