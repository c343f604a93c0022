/*
 * units.h -- named conversion constants.  Code works in SI; configs and
 * reports may use kph, kWh, degC, SLPM: convert at the boundary with these.
 */
#ifndef PMO_UNITS_H
#define PMO_UNITS_H

#define PMO_G_MPS2 9.81                 /* standard gravity used by the vehicle model */
#define PMO_KPH_PER_MPS 3.6             /* 1 m/s = 3.6 km/h */
#define PMO_J_PER_KWH 3.6e6
#define PMO_J_PER_KJ 1.0e3
#define PMO_W_PER_KW 1.0e3
#define PMO_S_PER_H 3600.0
#define PMO_S_PER_MIN 60.0
#define PMO_AS_PER_AH 3600.0
#define PMO_KELVIN_AT_0_DEGC 273.15
#define PMO_H2_LHV_JPKG 120.0e6         /* lower heating value of hydrogen */
#define PMO_H2_DENSITY_KGPM3_STP 0.0899 /* at 0 degC, 101.325 kPa (SLPM basis) */
#define PMO_FARADAY_CPMOL 96485.33212
#define PMO_H2_MOLAR_MASS_KGPMOL 2.01588e-3
#define PMO_M3_PER_L 1.0e-3

#endif /* PMO_UNITS_H */
