# A mid-size front-wheel-drive saloon for the two-track vehicle model (ga_nas.vehicle).
#
# Modelled on the class of the thesis's test vehicle (a Volvo 460: about 1250 kg with driver and
# instruments, wheelbase about 2.50 m, track about 1.45 m, McPherson front axle, rigid rear axle).
# The values are plausible for that class, not measurements of that car; each is given with its
# unit and meaning. Load your own file with `vehicle: path/to/car.yaml` in a manoeuvre spec.
#
# Axes: ISO 8855 (x forward, y left, z up); SI units; angles in radians (degrees in the comments).
# Camber values use the automotive sign (negative: the top of the wheel leans towards the car's
# centre line), the same on both sides.
#
# Derived numbers (for reference; computed by the model, not read):
#   total mass m = 1080 + 80 + 90 = 1250 kg, weight distribution 62 % front / 38 % rear,
#   static wheel loads 3801 N front, 2330 N rear; roll axis 0.164 m above the road under the
#   sprung centre of gravity, which is 0.56 m high; total centre of gravity 0.53 m high;
#   roll gradient m_b g h_c / (C - m_b g h_c) = 0.093 rad/g (5.3 deg/g); roll natural frequency
#   1.45 Hz with 36 % of critical damping.

name: midsize_fwd          # the name of this car (builtin:midsize_fwd)
description: >-
  Mid-size front-wheel-drive saloon (Volvo 460 class), McPherson front axle, rigid rear axle,
  TVD3 205/60R15 reference tyres.

cg_to_front_axle: 0.95    # a [m]: centre of gravity behind the front axle (wheelbase a + b = 2.50 m)
cg_to_rear_axle: 1.55     # b [m]: centre of gravity ahead of the rear axle
yaw_inertia: 1850.0       # I_zz [kg m^2]: whole vehicle about the vertical axis through its centre of gravity
                          #   (radius of gyration 1.22 m, about sqrt(a b): a dynamic index near 1)
gravity: 9.81             # [m/s^2]

body:                     # the sprung mass, rolling about the roll axis
  mass: 1080.0            # m_b [kg]: sprung mass (kerb mass, driver and measuring equipment, less the axles)
  cg_height_above_roll_axis: 0.40   # h_c [m]: sprung centre of gravity above the roll axis
  roll_inertia: 380.0     # [kg m^2]: roll inertia of the body about its own centre of gravity
                          #   (the model adds m_b h_c^2 for the inertia about the roll axis, Eq. 5.2)

front:                    # McPherson struts, anti-roll bar
  unsprung_mass: 80.0     # m_a,f [kg]: both front wheels, hubs, brakes, lower arms
  track: 1.44             # d_f [m]
  roll_centre_height: 0.08        # h_r,f [m]: roll centre above the road (low, as for McPherson struts)
  wheel_centre_height: 0.295      # r_e,f [m]: loaded radius of the tyre; height of the unsprung mass
  roll_stiffness: 30000.0 # C_f [N m/rad]: springs and anti-roll bar, 60 % of the total
  roll_damping: 2000.0    # K_f [N m s/rad]: dampers
  static_camber: -0.0087  # [rad] (-0.5 deg)
  roll_camber: 0.8        # [rad/rad]: the wheel leans 0.8 rad per rad of body roll (camber gain
                          #   relative to the body is roll_camber - 1 = -0.2 rad/rad, typical of struts)
  roll_steer: 0.0         # [rad/rad]: no roll steer
  static_toe: 0.0         # [rad]: toe-in per wheel

rear:                     # rigid (beam) axle on trailing arms with a Panhard rod
  unsprung_mass: 90.0     # m_a,r [kg]: the axle beam, both wheels, hubs, brakes
  track: 1.45             # d_r [m]
  roll_centre_height: 0.30        # h_r,r [m]: at the Panhard rod (high, as for rigid axles)
  wheel_centre_height: 0.295      # r_e,r [m]
  roll_stiffness: 20000.0 # C_r [N m/rad]: springs, 40 % of the total
  roll_damping: 1600.0    # K_r [N m s/rad]
  static_camber: -0.0087  # [rad] (-0.5 deg)
  roll_camber: 0.0        # [rad/rad]: a rigid axle keeps the wheels upright when the body rolls
  roll_steer: 0.0         # [rad/rad]
  static_toe: 0.0         # [rad]

steering:
  caster: 0.035           # [rad] (2 deg): steering the front wheels leans them towards the turn
                          #   (camber change -sin(caster) sin(steer) at both front wheels, ISO-W)

suspension:               # front MacPherson struts: the measurement model of the suspension sensors
                          # (ga_nas.vehicle.suspension, thesis Sec. 5.4.1, Figs. 5.9-5.14).
                          # Design position (static load, straight ahead), left wheel, vehicle axes,
                          # origin at the contact-patch centre; the right wheel is the mirror image.
                          # The thesis gives no dimensions of the Volvo 460's suspension: these are
                          # typical values for a MacPherson front axle of a mid-size FWD car of the
                          # 1990s (Reimpell, Stoll & Betzler, The Automotive Chassis, 2001, ch. 3:
                          # king-pin inclination 10-15 deg, caster 1-3 deg, scrub radius -20..+30 mm,
                          # trail 10-30 mm for FWD cars), chosen so that the king-pin lies "almost at
                          # the centre of the wheel" (Sec. 5.4.1): 44 mm inboard of the wheel plane.
                          # The caster is steering.caster below (2 deg).
  kingpin_inclination: 0.227      # [rad] (13 deg): steering axis tilt in the y-z plane, top inboard
  scrub_radius: 0.015             # [m]: the axis meets the road 15 mm inboard of the contact centre
  mechanical_trail: 0.015         # [m]: ... and 15 mm ahead of it (caster 2 deg through the wheel
                                  #   centre would give 10 mm; a small forward offset added)
  ball_joint_height: 0.12         # [m]: lower ball joint above the road (wheel centre at 0.295 m)
  strut_mount_height: 0.72        # [m]: upper strut mount (the top of the inner wing)
  wishbone_length: 0.36           # [m]: lower arm, pivot axis to ball joint
  wishbone_inclination: 0.0       # [rad]: the arm is level in the design position
  steering_arm_height: 0.20       # [m]: outer joint of the steering link (tie rod)
  steering_arm_length: 0.13       # [m]: ... 130 mm behind the steering axis (rack behind the axle)
  tie_rod_length: 0.33            # [m]: steering link, level and lateral in the design position
  steering_ratio: 18.0            # [-]: steering-wheel angle per road-wheel angle (rack and pinion,
                                  #   typical 16-20 for a car of this class)
  steering_compliance: 4.0e-5     # [rad/(N m)]: road-wheel angle per moment about the two steering
                                  #   axes (a steering stiffness of 25 kN m/rad at the road wheels,
                                  #   column, rack mounts and bushings together)
  tyre_vertical_stiffness: 209651 # [N/m]: VERTICAL_STIFFNESS of the TVD3 tyre file
  anti_roll_bar:                  # linked to the struts by drop links (Sec. 5.4.1)
    torsional_stiffness: 300.0    # [N m/rad]: gives a roll stiffness of k_t (d_f / arm)^2 = 10 kN m/rad,
                                  #   a third of front.roll_stiffness (the springs the rest)
    arm_length: 0.25              # [m]: bar axis to drop link
    link_height: 0.45             # [m]: drop-link joint on the strut above the road
    link_offset: 0.10             # [m]: ... 100 mm ahead of the steering axis (a bar ahead of the axle)

tyre:                     # the same tyre at all four wheels (mirrored on the right-hand side)
  file: builtin:tvd3      # TVD3 205/60R15 91V reference tyre, Pacejka & Besselink (2012), MF 6.1
  relaxation_length: 0.60 # l_rel [m] at the reference load (thesis Sec. 3.4: 0.60 m at 4000 N)
  relaxation_reference_load: 4000.0   # [N]
  relaxation_load_exponent: 0.5       # l_rel grows like the cornering stiffness, about Fz^0.5 near 4 kN
  friction_reference_load: null       # [N]: road mu = the tyre's peak muy at this load; null: FNOMIN (4000 N)

resistance:               # overcome by the driven wheels to hold the speed
  rolling: 0.012          # rolling resistance coefficient [-]
  drag_area: 0.62         # c_d A [m^2] (c_d 0.32, frontal area 1.95 m^2)
  air_density: 1.2        # [kg/m^3]

drive:
  axle: front             # front-wheel drive
