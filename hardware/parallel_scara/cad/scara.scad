// Printable parts of the parallel (five-bar) SCARA of [ParallelScara] (labkit).
//
// Every dimension comes from params.scad, which labkit.maker.cad writes from
// labkit.robots.ParallelScara() (e, l1, l2), hardware/parallel_scara.toml (home pose) and
// labkit.vision.scara_camera() (camera position); the only numbers here are cosmetic (corner
// radii, facets). Do not add sizes here: change the model or the overrides of
// labkit.maker.cad.scara_params() and regenerate (python -m labkit.maker.cad --params).
//
// Export one part:  openscad -o proximal_left.stl -D 'part="proximal_left"' scara.scad
// or all of them:    python -m labkit.maker.cad --out DIR
//
// Frames. Arms: local, lying as printed (z = 0 on the bed), first hole on the origin, second
// at (l, 0). tcp_holder: TCP axis on the origin, as assembled. tcp_marker: flipped for printing
// (coloured face on the bed). base and camera_mount: in the robot frame (x, y as in
// labkit.robots.ParallelScara, mm; z up from the table); print the base upside down and the
// camera mount on its side (see README "Printing the parts"). board_locator and homing_jig: in the
// robot frame too, as they lie on the table; print both as exported.

include <params.scad>

part = "assembly"; // [assembly, proximal_left, proximal_right, distal_arm, base, tcp_holder, tcp_marker, camera_mount, board_locator, homing_jig]

$fn = 64;
eps = 0.01;

function hex_d(af) = af / cos(30);          // circumscribed diameter of a hexagon, across flats af

// ---------------------------------------------------------------------------- arms
// proximal arm: motor shaft (double-D) at the origin, elbow bolt at (l1, 0)
module proximal_arm(right = false) {
    boss_h = right ? prox_boss_h_right : prox_boss_h_left;
    difference() {
        union() {
            linear_extrude(prox_t) hull() {
                circle(d = hub_d);
                translate([l1, 0]) circle(d = prox_end_d);
            }
            translate([l1, 0, prox_t - eps]) {
                // the right arm's pillar lifts its distal arm one level (over the left distal arm)
                if (boss_h > gap + eps) cylinder(d = pillar_d, h = boss_h - gap + eps);
                // thin boss: touches only the bearing's inner ring
                translate([0, 0, boss_h - gap]) cylinder(d = bearing_inner_d, h = gap + eps);
            }
        }
        // 28BYJ-48 shaft: 5 mm with flats 3 mm apart
        translate([0, 0, -1]) linear_extrude(prox_t + 2) intersection() {
            circle(d = motor_shaft_d + fit_hole);
            square([motor_shaft_flats + fit_press, motor_shaft_d + 2], center = true);
        }
        // elbow: M4 bolt from the top, nut trapped in the underside
        translate([l1, 0, -1]) cylinder(d = m4_clear_d, h = prox_t + boss_h + 2);
        translate([l1, 0, -eps]) rotate(30) cylinder(d = hex_d(m4_nut_af + fit_hole), h = m4_nut_h + eps, $fn = 6);
    }
}

// distal arm: a bearing bore at each end, (0, 0) elbow and (l2, 0) TCP; both distal arms are this part
module distal_arm() {
    difference() {
        linear_extrude(distal_t) union() {
            circle(d = ring_d);
            translate([l2, 0]) circle(d = ring_d);
            translate([0, -distal_w / 2]) square([l2, distal_w]);
        }
        for (x = [0, l2]) translate([x, 0, -1]) cylinder(d = bearing_od + fit_press, h = distal_t + 2);
    }
}

// ---------------------------------------------------------------------------- TCP
// magnet cup (below the arms), as assembled: TCP axis on the origin, z = 0 at the cup's rim
module tcp_holder() {
    h = holder_top_z - holder_bottom_z;
    cup = magnet_top_z - holder_bottom_z;          // depth of the magnet pocket
    nut_top = tcp_nut_top_z - holder_bottom_z;
    difference() {
        union() {
            cylinder(d = holder_d, h = h);
            translate([0, 0, h - eps]) cylinder(d = bearing_inner_d, h = gap + eps);
        }
        translate([0, 0, -1]) cylinder(d = magnet_d + fit_press, h = cup + 1);
        // M4 bolt from the marker down into a nut pushed up into this hex hole from the cup
        translate([0, 0, -1]) cylinder(d = m4_clear_d, h = h + gap + 2);
        translate([0, 0, cup - eps]) rotate(30)
            cylinder(d = hex_d(m4_nut_af + fit_hole), h = nut_top - cup + eps, $fn = 6);
        // the magnet's two wires leave sideways over its top face
        translate([0, -magnet_wire_slot / 2, cup - eps]) cube([holder_d, magnet_wire_slot, magnet_wire_slot]);
    }
}

// colour marker on the TCP bolt ([ParallelScara] Fig 11a: a coloured screw head holding the magnet).
// Flipped for printing: the coloured face with the recess for the M4 button head lies on the bed.
module tcp_marker() {
    difference() {
        union() {
            cylinder(d = marker_d, h = marker_t);
            translate([0, 0, marker_t - eps]) cylinder(d = bearing_inner_d, h = gap + eps);
        }
        translate([0, 0, -eps]) cylinder(d = marker_recess_d, h = marker_recess_h + eps);
        translate([0, 0, -1]) cylinder(d = m4_clear_d, h = marker_t + gap + 2);
    }
}

// ---------------------------------------------------------------------------- base
module rounded_box(x0, x1, y0, y1, z0, z1, r) {
    translate([0, 0, z0]) linear_extrude(z1 - z0)
        offset(r = r, $fn = 24) offset(delta = -r) translate([x0, y0]) square([x1 - x0, y1 - y0]);
}

// one 28BYJ-48 pocket (motor inserted from below, ears screwed up against the deck); s = -1 left, +1 right
module motor_pocket(s) {
    sx = s * e;                                   // shaft axis (the model's O_L / O_R)
    cy = -motor_shaft_offset;                     // body centre lies behind the shaft
    translate([sx, cy, -1]) cylinder(d = motor_body_d + 2 * clear, h = motor_mount_z + 1);
    // ears and the nuts under them
    hull() for (dx = [-1, 1]) translate([sx + dx * motor_ear_spacing / 2, cy, -1])
        cylinder(d = ear_pocket_d, h = motor_mount_z + 1, $fn = 32);
    // the blue wire cover and the cable's way out through the side wall
    translate([sx - motor_cover_w / 2 - clear, cy - motor_cover_reach - clear, -1])
        cube([motor_cover_w + 2 * clear, motor_cover_reach + clear, motor_mount_z + 1]);
    translate([s > 0 ? sx : -base_half_w - 1, cy - motor_cover_reach - clear, -1])
        cube([base_half_w + 1 - e, cable_slot_w, cable_slot_h + 1]);
    // shaft boss and shaft
    translate([sx, 0, motor_mount_z - eps]) cylinder(d = motor_boss_d + 2 * clear, h = motor_boss_h + clear + eps);
    translate([sx, 0, motor_mount_z]) cylinder(d = motor_shaft_d + 2, h = deck_t + 1, $fn = 32);
    // countersunk M4 screws through the deck and the ears
    for (dx = [-1, 1]) translate([sx + dx * motor_ear_spacing / 2, cy, 0]) {
        translate([0, 0, motor_mount_z - 1]) cylinder(d = m4_clear_d, h = deck_t + 2, $fn = 32);
        translate([0, 0, deck_top_z - m4_csk_d / 2 + eps])     // 90 degree countersink, flush with the deck
            cylinder(d1 = 0, d2 = m4_csk_d + fit_hole, h = m4_csk_d / 2 + fit_hole / 2, $fn = 32);
    }
}

module base() {
    difference() {
        rounded_box(-base_half_w, base_half_w, base_back_y, base_front_y, 0, deck_top_z, base_corner_r);
        motor_pocket(-1);
        motor_pocket(1);
        // socket for the camera post and the M3 screw that holds it (from the back)
        translate([post_x0 - clear, camera_post_y - post_d / 2 - clear, socket_floor_z])
            cube([post_t + 2 * clear, post_d + 2 * clear, deck_top_z]);
        translate([post_x0 + post_t / 2, base_back_y - 1, socket_screw_z]) rotate([-90, 0, 0])
            cylinder(d = m3_clear_d, h = base_wall + post_d + 2);
        // lightening pocket behind the motors, open at the bottom
        rounded_box(-base_half_w + base_wall, base_half_w - base_wall, base_back_y + base_wall,
                    -motor_shaft_offset - motor_cover_reach - clear - base_wall, -1, socket_floor_z - base_wall, 2);
    }
}

// ---------------------------------------------------------------------------- camera
module camera_mount() {
    top = camera_pad_z + boom_h;
    difference() {
        union() {
            translate([post_x0, camera_post_y - post_d / 2, socket_floor_z])
                cube([post_t, post_d, top - socket_floor_z]);
            translate([post_x0, camera_post_y - post_d / 2, camera_pad_z])
                cube([post_t, camera_y - camera_post_y + post_d / 2 + camera_pad / 2, boom_h]);
            translate([camera_x - camera_pad / 2, camera_y - camera_pad / 2, camera_pad_z])
                cube([camera_pad, camera_pad, camera_pad_t]);
            // gusset in the corner between post and boom
            translate([post_x0, 0, 0]) rotate([90, 0, 90]) linear_extrude(post_t) polygon([
                [camera_post_y + post_d / 2 - eps, camera_pad_z + eps],
                [camera_post_y + post_d / 2 + gusset, camera_pad_z + eps],
                [camera_post_y + post_d / 2 - eps, camera_pad_z - gusset]]);
        }
        // centre hole on the lens axis (cable, and a sight to align the camera)
        translate([camera_x, camera_y, camera_pad_z - 1]) cylinder(d = camera_hole_d, h = camera_pad_t + 2);
        // pilot holes for the camera board (M2 self-tapping, board hangs below on spacers)
        for (dx = [-1, 1], dy = [-1, 1])
            translate([camera_x + dx * camera_board_holes / 2, camera_y + dy * camera_board_holes / 2,
                       camera_pad_z - 1])
                cylinder(d = m2_pilot_d, h = boom_h + 2, $fn = 24);
        // pilot hole for the M3 screw through the base's back wall
        translate([post_x0 + post_t / 2, camera_post_y - post_d / 2 - 1, socket_screw_z]) rotate([-90, 0, 0])
            cylinder(d = m3_pilot_d, h = post_d + 2, $fn = 24);
    }
}

// ---------------------------------------------------------------------------- registration
// the base's footprint (the rounded box of base()), grown by `grow`
module base_outline(grow) {
    offset(r = grow, $fn = 48) offset(r = base_corner_r, $fn = 24) offset(delta = -base_corner_r)
        translate([-base_half_w, base_back_y]) square([2 * base_half_w, base_front_y - base_back_y]);
}

// lies on the table for good: its fence hugs the base's front and sides (fence_gap all round), its
// window holds the checkerboard (cut along the squares' outer edge) where the calibration expects it;
// the white plate around the window is the board's margin. Two holes take the homing jig's pegs.
module board_locator() {
    W = locator_half_w;
    difference() {
        union() {
            linear_extrude(locator_t) translate([-W, base_front_y]) square([2 * W, locator_y1 - base_front_y]);
            linear_extrude(fence_h) intersection() {
                difference() { base_outline(fence_gap + fence_w); base_outline(fence_gap); }
                translate([-W, fence_y0]) square([2 * W, fence_front_y + 1 - fence_y0]);
            }
        }
        translate([0, 0, -1]) linear_extrude(fence_h + 2) {
            base_outline(fence_gap);
            translate([board_window[0], board_window[1]])
                square([board_window[2] - board_window[0], board_window[3] - board_window[1]]);
            for (s = [-1, 1]) translate([s * peg_x, peg_y]) circle(d = peg_d + fit_hole, $fn = 32);
        }
    }
}

// the U-shaped slot of the homing jig: half round on the home TCP, flaring open towards +y
module cradle_slot(h) {
    flare = 4;
    translate([home_tcp[0], home_tcp[1], 0]) linear_extrude(h) {
        circle(r = cradle_r, $fn = 96);
        polygon([[-cradle_r, 0], [cradle_r, 0], [cradle_r + flare, jig_front_y - home_tcp[1] + 1],
                 [-cradle_r - flare, jig_front_y - home_tcp[1] + 1]]);
    }
}

// sits on the locator (pegs in its holes) while the robot is homed by hand: push the magnet back into
// the cradle, check the elbows over the sight holes, lift the jig off, start labkit
module homing_jig() {
    outer = cradle_r + cradle_wall;
    hx = home_tcp[0];
    hy = home_tcp[1];
    difference() {
        union() {
            translate([0, 0, jig_z0]) linear_extrude(jig_t) hull() {
                translate([hx - outer, hy - outer]) square([2 * outer, jig_front_y - hy + outer]);
                for (e = home_elbows) translate(e) circle(d = sight_pad_d, $fn = 32);
                for (s = [-1, 1]) translate([s * peg_x, peg_y]) circle(d = peg_d + 6, $fn = 32);
            }
            translate([0, 0, jig_top_z - eps]) linear_extrude(cradle_h + eps) hull() {
                translate([hx, hy]) circle(r = outer, $fn = 96);
                translate([hx - outer - 4, hy]) square([2 * outer + 8, jig_front_y - hy]);
            }
            for (s = [-1, 1]) translate([s * peg_x, peg_y, fit_hole]) cylinder(d = peg_d, h = jig_z0 - fit_hole + eps,
                                                                              $fn = 32);
        }
        translate([0, 0, -1]) cradle_slot(cradle_top_z + 2);
        for (e = home_elbows) translate([e[0], e[1], -1]) cylinder(d = sight_d, h = cradle_top_z + 2, $fn = 24);
    }
}

// ---------------------------------------------------------------------------- assembly (preview only)
module vitamin_motor(s) {
    color("silver") translate([s * e, -motor_shaft_offset, motor_mount_z - motor_body_h])
        cylinder(d = motor_body_d, h = motor_body_h);
    color("steelblue")
        translate([s * e - motor_cover_w / 2, -motor_shaft_offset - motor_cover_reach, motor_mount_z - motor_cover_h])
            cube([motor_cover_w, motor_cover_reach, motor_cover_h]);
    color("goldenrod") translate([s * e, 0, motor_mount_z]) cylinder(d = motor_shaft_d, h = motor_shaft_len);
}

module vitamin_bearing(z) {
    color("gainsboro") translate([0, 0, z]) difference() {
        cylinder(d = bearing_od, h = bearing_w);
        translate([0, 0, -1]) cylinder(d = bearing_bore, h = bearing_w + 2);
    }
}

module checkerboard() {
    for (i = [0 : board_squares - 1], j = [0 : board_squares - 1])
        color((i + j) % 2 == 0 ? "black" : "white")
            translate([board_centre[0] + (i - board_squares / 2) * board_square,
                       board_centre[1] + (j - board_squares / 2) * board_square, 0])
                cube([board_square, board_square, 0.2]);
}

module assembly() {
    AL = [-e + l1 * cos(home_phi[0]), l1 * sin(home_phi[0])];
    AR = [e + l1 * cos(home_phi[1]), l1 * sin(home_phi[1])];
    color("orange") base();
    vitamin_motor(-1);
    vitamin_motor(1);
    color("royalblue") translate([-e, 0, prox_z]) rotate(home_phi[0]) proximal_arm(false);
    color("crimson") translate([e, 0, prox_z]) rotate(home_phi[1]) proximal_arm(true);
    color("deepskyblue") translate([AL[0], AL[1], distal1_z]) rotate(home_gamma[0]) distal_arm();
    color("tomato") translate([AR[0], AR[1], distal2_z]) rotate(home_gamma[1]) distal_arm();
    translate([AL[0], AL[1], 0]) vitamin_bearing(distal1_z);
    translate([AR[0], AR[1], 0]) vitamin_bearing(distal2_z);
    translate([home_tcp[0], home_tcp[1], 0]) {
        vitamin_bearing(distal1_z);
        vitamin_bearing(distal2_z);
        color("dimgray") translate([0, 0, holder_bottom_z]) tcp_holder();
        color("darkslategray") translate([0, 0, magnet_bottom_z])
            cylinder(d = magnet_d, h = magnet_top_z - magnet_bottom_z);
        color("magenta") translate([0, 0, marker_top_z]) mirror([0, 0, 1]) tcp_marker();
    }
    color("lightgray") camera_mount();
    board_z = camera_pad_z - camera_spacer - camera_board_t;
    color("green") translate([camera_x - camera_board / 2, camera_y - camera_board / 2, board_z])
        cube([camera_board, camera_board, camera_board_t]);
    color("black") translate([camera_x, camera_y, camera_h]) cylinder(d = camera_lens_d, h = board_z - camera_h);
    checkerboard();
    color("white") board_locator();
    color("gold") homing_jig();
}

if (part == "assembly") assembly();
else if (part == "proximal_left") proximal_arm(false);
else if (part == "proximal_right") proximal_arm(true);
else if (part == "distal_arm") distal_arm();
else if (part == "base") base();
else if (part == "tcp_holder") tcp_holder();
else if (part == "tcp_marker") tcp_marker();
else if (part == "camera_mount") camera_mount();
else if (part == "board_locator") board_locator();
else if (part == "homing_jig") homing_jig();
else assert(false, str("unknown part \"", part, "\"; allowed: assembly, proximal_left, proximal_right, ",
                       "distal_arm, base, tcp_holder, tcp_marker, camera_mount, board_locator, homing_jig"));
