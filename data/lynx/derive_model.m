% Derives data/lynx/model.json's matrices from the Westland Lynx hover model of
% Skogestad & Postlethwaite (2005), as Octave's control package ships it
% (WestlandLynx(), octave-control; the book's helicopter case study, Section 13.2).
% Run: octave-cli --no-gui --norc -q derive_model.m  (prints the trim attitude and the A, B, E, C rows)
%
% The transformation (docs/model-reconstruction.md, "Westland Lynx"):
%   published states  [theta phi p q xi v_x v_y v_z], velocities in ft/s, v_z down
%   hfc's states      [theta phi p q r  u   v   w  ], velocities in m/s,  w up
%   x_hfc = T x_pub,  T = diag(1, 1, 1, 1, 1, f, f, -f),  f = 0.3048 m/ft
%   A_hfc = T A T^-1,  B_hfc = T B d,  d = 180/pi deg/rad: the published inputs are
%   blade-pitch angles in degrees (the source states no unit; docs/model-reconstruction.md
%   shows why degrees), hfc's are in rad,
%   E_hfc = -A_hfc(:, 6:8): the aerodynamic forces and moments depend on the
%   air-relative velocity (hover: no trim airspeed), so a body-frame wind w_b
%   enters as -A(:, velocity) w_b; the kinematic rows (theta, phi) have no
%   velocity entries, so the wind reaches only the force and moment rows.
%   C_hfc: the outputs hfc's velocity loops track and its position loops integrate,
%   the heading-frame velocities (forward, right, climb) and the heading rate at
%   the trim attitude (phi0, theta0) read from the kinematic rows of A:
%     forward = c_th u + s_th s_ph v - s_th c_ph w,   right = c_ph v + s_ph w,
%     climb   = s_th u - c_th s_ph v + c_th c_ph w,   heading rate = (s_ph q + c_ph r) / c_th
%   (the climb and heading-rate rows are the book's own outputs H_dot and psi_dot).
pkg load control
sys = WestlandLynx();
[A, B] = ssdata(sys);
f = 0.3048;
T = diag([1 1 1 1 1 f f -f]);
Ah = T * A / T;
Bh = T * B * (180 / pi);
Eh = -Ah(:, 6:8);
cph = A(1, 4); sph = -A(1, 5); ph = atan2(sph, cph); th = atan(A(2, 5) / cph);
cph = cos(ph); sph = sin(ph); cth = cos(th); sth = sin(th);
Ch = zeros(4, 8);
Ch(1, 6:8) = [cth, sth * sph, -sth * cph];
Ch(2, 6:8) = [0, cph, sph];
Ch(3, 6:8) = [sth, -cth * sph, cth * cph];
Ch(4, 4:5) = [sph / cth, cph / cth];
function print_matrix(name, M)
  printf('"%s": [\n', name);
  for i = 1:rows(M)
    printf('  [%s]%s\n', strjoin(arrayfun(@(v) sprintf('%.17g', v), M(i, :), 'UniformOutput', false), ', '), ifelse_str(i < rows(M), ',', ''));
  end
  printf(']\n');
end
function s = ifelse_str(c, a, b)
  if c, s = a; else, s = b; end
end
printf('"trim_attitude_rad": {"phi": %.17g, "theta": %.17g}\n', ph, th);
print_matrix('A', Ah); print_matrix('B', Bh); print_matrix('E', Eh); print_matrix('C', Ch);
printf('open-loop eigenvalues (1/s):\n'); disp(eig(A));
