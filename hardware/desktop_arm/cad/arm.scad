// Printable parts of the desktop 3-DOF arm of [DesktopArm] (labkit).
//
// Every dimension comes from params.scad, which labkit.maker.cad_arm writes from
// labkit.robots.DesktopArm() (d1, a1, a2, a3 and the joint ranges of [DesktopArm] Table 3),
// hardware/desktop_arm.toml (home pose) and the bought parts' sizes; the only numbers here are
// cosmetic (facets) and the preview's vitamins. Do not add sizes here: change the model or the
// overrides of labkit.maker.cad_arm.arm_params() and regenerate (labkit cad desktop_arm --params).
//
// Export one part:  openscad -o turret.stl -D 'part="turret"' arm.scad
// or all of them:    labkit cad desktop_arm --out DIR
//
// Frames. base and turret: the robot frame (x forward, y left, z up from the table; theta1 = 0):
// the base axis is the z axis, the shoulder axis the line x = 0, z = d1. rocker and gripper_link:
// robot-oriented, their joint axis (elbow, wrist) on the y axis through the origin, at their own y
// (their orientation never changes: the parallelograms keep it). Flat links (upper_arm_drive,
// upper_arm_idler, forearm, rods) and spacers: lying as printed (z = 0 on the bed), first axis on the
// origin, second at (a, 0).

include <params.scad>

part = "assembly"; // [assembly, base, turret, upper_arm_drive, upper_arm_idler, arm_spacer, forearm, rocker, rod_upper, rod_fore, gripper_link, pivot_spacer]

$fn = 64;
eps = 0.01;

function hex_d(af) = af / cos(30);          // circumscribed diameter of a hexagon, across flats af

// ---------------------------------------------------------------------------- common holes
// 8 mm D-flat output shaft along +z from z = 0
module dshaft(h) {
    linear_extrude(h) intersection() {
        circle(d = shaft_d + fit_hole);
        translate([-shaft_d, -shaft_d]) square([2 * shaft_d, shaft_d + shaft_d / 2 - shaft_flat + fit_hole / 2]);
    }
}

// M3 grub screw along +x at height z of a hub of radius r; its nut drops into a slot open towards z_open
module grub(r, z, z_open) {
    translate([0, 0, z]) rotate([0, 90, 0]) cylinder(d = m3_clear_d, h = r + 1, $fn = 24);
    x0 = shaft_d / 2 + 1.2;
    lo = min(z - hex_d(m3_nut_af) / 2 - 0.2, z_open);
    hi = max(z + hex_d(m3_nut_af) / 2 + 0.2, z_open);
    translate([x0, -(m3_nut_af + fit_hole) / 2, lo - (z_open <= lo ? 1 : 0)])
        cube([m3_nut_h + 0.4, m3_nut_af + fit_hole, hi - lo + 1]);
}

// a gearmotor's face on the plane z = 0, the bracket below it (z in [-t, 0]): shaft hole, centring
// recess, four countersunk screws from the far face
module motor_mount(t) {
    translate([0, 0, -t - 1]) cylinder(d = shaft_d + 2, h = t + 2, $fn = 32);
    translate([0, 0, -pilot_h - 0.2]) cylinder(d = pilot_d + fit_hole, h = pilot_h + 0.2 + eps);
    for (k = [0 : 3]) rotate(45 + 90 * k) translate([mount_pcd / 2, 0, 0]) {
        translate([0, 0, -t - 1]) cylinder(d = mount_hole_d, h = t + 2, $fn = 24);
        translate([0, 0, -t - eps]) cylinder(d1 = mount_csk_d + fit_hole, d2 = 0, h = (mount_csk_d + fit_hole) / 2,
                                             $fn = 24);
    }
}

// an M3 pivot through a robot-oriented slab (y from y_slab_out to y_slab_in) at (x, z) = pv, nut inside
module pivot_hole(pv) {
    translate([pv[0], y_slab_in + 1, pv[1]]) rotate([90, 0, 0]) cylinder(d = m3_clear_d, h = bearing_w + 2, $fn = 24);
    translate([pv[0], y_slab_in + eps, pv[1]]) rotate([90, 0, 0]) rotate(30)
        cylinder(d = hex_d(m3_nut_af + fit_hole), h = m3_nut_h + 0.2, $fn = 6);
}

// a 608ZZ bore through the slab, on the y axis through (0, z)
module slab_bearing(z = 0) {
    translate([0, y_slab_in + 1, z]) rotate([90, 0, 0]) cylinder(d = bearing_od + fit_press, h = bearing_w + 2);
}

// a plate in the x-z plane from y = y1 towards -y, thickness t, outline given as 2-D (x, z) children
module xz_plate(y1, t) {
    translate([0, y1, 0]) rotate([90, 0, 0]) linear_extrude(t) children();
}

// ---------------------------------------------------------------------------- base and turret
// fixed: the tower holds the base gearmotor from the deck (face up), the 6809 sits on its neck
module base() {
    difference() {
        union() {
            rotate_extrude($fn = 96) polygon([
                [r_body_in, 0], [r_tower, 0], [r_tower, z_outer_cone], [r_land, z_bearing_bot],
                [r_neck, z_bearing_bot], [r_neck, z_deck_top], [0, z_deck_top], [0, z_face],
                [r_neck_in, z_face], [r_neck_in, z_inner_cone], [r_body_in, z_body_top]]);
            difference() {
                cylinder(r = r_tower + flange_w, h = flange_t, $fn = 96);
                translate([0, 0, -1]) cylinder(r = r_body_in, h = flange_t + 2, $fn = 96);
            }
        }
        translate([0, 0, z_face]) mirror([0, 0, 1]) motor_mount(deck_t);
        for (k = [0 : 3]) rotate(45 + 90 * k) translate([r_tower + flange_w / 2, 0, -1])
            cylinder(d = m4_clear_d, h = flange_t + 2, $fn = 24);
        // the motor's cable leaves at the back
        translate([-r_tower - flange_w - 1, -8, -1]) cube([flange_w + 2 * wall + 2, 16, 14]);
    }
}

module cheek_outline(r) {
    hull() {
        translate([0, d1]) circle(r = r);
        translate([-r, z_floor_top - eps]) square([2 * r, 1]);
    }
}

// turns on the 6809 (skirt on its outer ring), the base shaft in its hub; cheek A carries the
// shoulder gearmotor, cheek B the shoulder's 608ZZ and rod 1's fixed pivot
module turret() {
    difference() {
        union() {
            rotate_extrude($fn = 96) polygon([
                [r_skirt_in, z_bearing_bot], [r_skirt_out, z_bearing_bot], [r_skirt_out, z_floor_bot + eps],
                [base_bearing_od / 2 - 2.5, z_floor_bot + eps], [base_bearing_od / 2 - 2.5, z_deck_top],
                [r_skirt_in, z_deck_top]]);
            translate([0, 0, z_floor_bot]) cylinder(r = r_floor, h = floor_t, $fn = 96);
            translate([0, 0, z_floor_top - eps]) cylinder(d = hub_d, h = z_hub_top - z_floor_top + eps);
            xz_plate(y_cheek_a_out, cheek_t) cheek_outline(r_cheek_a);
            xz_plate(y_slab_in, bearing_w) hull() {
                cheek_outline(r_cheek_b);
                translate([p1[0], d1 + p1[1]]) circle(d = pivot_pad_d);
            }
        }
        translate([0, 0, z_floor_bot - 1]) dshaft(z_hub_top - z_floor_bot + 2);
        grub(hub_d / 2, (z_floor_top + z_hub_top) / 2, z_hub_top);
        translate([0, y_cheek_a_out, d1]) rotate([-90, 0, 0]) motor_mount(cheek_t);
        slab_bearing(d1);
        translate([0, 0, d1]) pivot_hole(p1);
    }
}

// ---------------------------------------------------------------------------- links (flat, as printed)
// upper arm, motor side: the shoulder shaft's D-hub (with a boss towards cheek A), the elbow gearmotor
module upper_arm_drive() {
    difference() {
        union() {
            linear_extrude(plate_t) hull() {
                circle(d = shoulder_end_d);
                translate([a1, 0]) circle(r = r_elbow_end);
            }
            translate([0, 0, plate_t - eps]) cylinder(d = hub_d, h = boss_h + eps);
        }
        translate([0, 0, -1]) dshaft(plate_t + boss_h + 2);
        grub(hub_d / 2, plate_t + boss_h / 2, plate_t + boss_h);
        translate([a1, 0, plate_t]) motor_mount(plate_t);
        for (x = spacer_x) translate([x, 0, -1]) cylinder(d = m4_clear_d, h = plate_t + 2, $fn = 24);
    }
}

// upper arm, bearing side: the shoulder bolt, the elbow's 608ZZ, nuts of the spacer bolts outside
module upper_arm_idler() {
    difference() {
        linear_extrude(bearing_w) hull() {
            circle(d = shoulder_end_d);
            translate([a1, 0]) circle(r = r_cheek_b);
        }
        translate([0, 0, -1]) cylinder(d = m8_clear_d, h = bearing_w + 2, $fn = 32);
        translate([a1, 0, -1]) cylinder(d = bearing_od + fit_press, h = bearing_w + 2);
        for (x = spacer_x) translate([x, 0, 0]) {
            translate([0, 0, -1]) cylinder(d = m4_clear_d, h = bearing_w + 2, $fn = 24);
            translate([0, 0, bearing_w - m4_nut_h - 0.2]) rotate(30)
                cylinder(d = hex_d(m4_nut_af + fit_hole), h = m4_nut_h + 1, $fn = 6);
        }
    }
}

module tube(d_out, d_in, h) {
    difference() {
        cylinder(d = d_out, h = h, $fn = 32);
        translate([0, 0, -1]) cylinder(d = d_in, h = h + 2, $fn = 24);
    }
}

module arm_spacer() { tube(10, m4_clear_d, arm_spacer_l); }
module pivot_spacer() { tube(7, m3_clear_d, pivot_spacer_l); }

// forearm, printed on its motor-side face: the elbow's D-hub with a captive M8 nut in its far face
// (the elbow bolt clamps the rocker's and the idler plate's 608ZZ inner rings against it), the wrist
// bolt through a boss that reaches the gripper link's bearing
module forearm() {
    hub_r = hub_d / 2 + 4;
    difference() {
        union() {
            linear_extrude(fore_t) hull() {
                circle(r = hub_r);
                translate([a2, 0]) circle(r = 10);
            }
            cylinder(r = hub_r, h = 2 * fore_hub_h);
            translate([a2, 0, fore_t - eps]) cylinder(d = 16, h = wrist_boss_l + eps);
        }
        translate([0, 0, -1]) dshaft(dbore_depth + 1);
        // the elbow bolt comes in from the far face into the captive nut; its hole stops at the D-hub's floor
        translate([0, 0, dbore_depth - eps]) cylinder(d = m8_clear_d, h = 2 * fore_hub_h - dbore_depth + 1, $fn = 32);
        translate([0, 0, 2 * fore_hub_h - m8_nut_h]) rotate(30)
            cylinder(d = hex_d(m8_nut_af + fit_hole), h = m8_nut_h + 1, $fn = 6);
        grub(hub_r, dbore_depth / 2, 0);
        translate([a2, 0, -1]) cylinder(d = m8_clear_d, h = fore_t + wrist_boss_l + 2, $fn = 32);
    }
}

// a parallelogram rod, a 623ZZ pressed into each end, `length` between them
module rod(length) {
    linear_extrude(rod_bearing_w) difference() {
        hull() {
            circle(d = rod_end_d);
            translate([length, 0]) circle(d = rod_end_d);
        }
        for (x = [0, length]) translate([x, 0]) circle(d = rod_bearing_od + fit_press);
    }
}

// ---------------------------------------------------------------------------- parallelogram and gripper
// free on the elbow axis (its 608ZZ), held parallel to the turret by rod 1 and passing that on by rod 2
module rocker() {
    difference() {
        xz_plate(y_slab_in, bearing_w) hull() {
            circle(r = r_cheek_b);
            for (pv = [p1, p2]) translate(pv) circle(d = pivot_pad_d);
        }
        slab_bearing();
        for (pv = [p1, p2]) pivot_hole(pv);
    }
}

// the passive gripper link: wrist bearing, rod 2's pivot, and a tab whose underside takes the claw,
// the jaws' centre a3 in front of the wrist axis at its height (claw_drop below the tab) on y = 0
module gripper_link() {
    x0 = a3 - tab_len / 2;
    y1 = claw_holes / 2 + 6;
    difference() {
        union() {
            xz_plate(y_slab_in, bearing_w) hull() {
                circle(r = r_cheek_b);
                translate(p2) circle(d = pivot_pad_d);
                translate([x0, claw_drop]) square([tab_len, tab_t]);
            }
            translate([x0, y_slab_out, claw_drop]) cube([tab_len, y1 - y_slab_out, tab_t]);
        }
        slab_bearing();
        pivot_hole(p2);
        translate([a3, 0, claw_drop - 1]) cylinder(d = mark_d, h = tab_t + 2, $fn = 24);
        for (dx = [-1, 1], dy = [-1, 1])
            translate([a3 + dx * claw_holes / 2, dy * claw_holes / 2, claw_drop - 1])
                cylinder(d = m3_clear_d, h = tab_t + 2, $fn = 24);
    }
}

// ---------------------------------------------------------------------------- assembly (preview only)
// a flat link placed with its first axis at P = (x, z), tilted `ang` from the vertical (forward +),
// its bed face at y = ybed and the rest towards -y (or +y when up)
module place(P, ang, ybed, up = false) {
    translate([P[0], 0, P[1]]) rotate([0, ang - 90, 0]) translate([0, ybed, 0])
        if (up) mirror([0, 1, 0]) rotate([90, 0, 0]) children();
        else rotate([90, 0, 0]) children();
}

module vitamin_motor(gear_len) {      // gearmotor with its face on z = 0, body towards -z
    color("gray") translate([0, 0, -gear_len]) cylinder(d = gearbox_d, h = gear_len);
    color("dimgray") translate([-motor_sq / 2, -motor_sq / 2, -gear_len - motor_len]) cube([motor_sq, motor_sq, motor_len]);
}

module assembly() {
    t2 = home_q[1];
    t3 = home_q[2];
    S = [0, d1];
    E = S + a1 * [sin(t2), cos(t2)];
    W = E + a2 * [sin(t2 + t3), cos(t2 + t3)];
    color("orange") base();
    translate([0, 0, z_face]) vitamin_motor(gearbox_len_base);
    rotate(home_q[0]) {
        color("lightsteelblue") turret();
        translate([0, y_cheek_a_out, d1]) rotate([-90, 0, 0]) mirror([0, 0, 1]) vitamin_motor(gearbox_len_arm);
        color("royalblue") place(S, t2, y_drive_in, true) upper_arm_drive();
        color("deepskyblue") place(S, t2, y_idler_in) upper_arm_idler();
        for (x = spacer_x) color("white") place(S, t2, y_drive_in) translate([x, 0, 0]) arm_spacer();
        translate([E[0], y_drive_out, E[1]]) rotate([-90, 0, 0]) mirror([0, 0, 1]) vitamin_motor(gearbox_len_arm);
        color("crimson") place(E, t2 + t3, fore_hub_h) forearm();
        color("gold") translate([E[0], 0, E[1]]) rocker();
        color("gold") translate([W[0], 0, W[1]]) gripper_link();
        color("green") place(S + p1, t2, y_rod1) rod(a1);
        color("limegreen") place(E + p2, t2 + t3, y_rod2) rod(a2);
        for (P = [E + p2, W + p2]) color("white") translate([P[0], y_slab_out, P[1]]) rotate([90, 0, 0]) pivot_spacer();
        color("red") translate([W[0] + a3, 0, W[1]]) sphere(d = 6);     // the model's gripper centre
    }
}

if (part == "assembly") assembly();
else if (part == "base") base();
else if (part == "turret") turret();
else if (part == "upper_arm_drive") upper_arm_drive();
else if (part == "upper_arm_idler") upper_arm_idler();
else if (part == "arm_spacer") arm_spacer();
else if (part == "forearm") forearm();
else if (part == "rocker") rocker();
else if (part == "rod_upper") rod(a1);
else if (part == "rod_fore") rod(a2);
else if (part == "gripper_link") gripper_link();
else if (part == "pivot_spacer") pivot_spacer();
else assert(false, str("unknown part \"", part, "\"; allowed: assembly, base, turret, upper_arm_drive, ",
                       "upper_arm_idler, arm_spacer, forearm, rocker, rod_upper, rod_fore, gripper_link, pivot_spacer"));
