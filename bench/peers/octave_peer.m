% GNU Octave peer of the benchmark (octave, `scripts/setup-deps --bench`): the full car with
% piecewise-linear dampers written by hand (as bench/peers/fullcar.h), integrated by ode45
% (Dormand-Prince 5(4)) with its Events option: one terminal event per damper (V_i = 0, in the
% direction that leaves the damper's branch), a new ode45 from every event, and every damper
% whose V is within 1e-12 m/s of zero at the event flipped with it. The 1000-interval grid is
% ode45's output at the grid times of each segment. Prints rows in jn_bench's CSV format (the
% error columns are left for `jn_bench score`) and writes the grid and events files.
%
%   octave --no-gui -q bench/peers/octave_peer.m CASE RTOLS REPEATS OUTDIR
%   (CASE fc-pwl-heave or fc-pwl-roll, RTOLS "1e-4,1e-6")
1;

function car = make_car()
  l1 = 1.459; l2 = 1.486; d1 = 0.868; d2 = 0.837;
  H = [1 -l1 d1; 1 -l1 -d1; 1 l2 d2; 1 l2 -d2];
  car.B = [H -eye(4)];
  car.minv = 1 ./ [2369 4108 938 77 77 108.5 108.5]';
  car.ct = 258000;
  car.k = [55000 1e6 0 1e10; 55000 1e6 0 1e10; 60000 1.2e6 0 1.2e10; 60000 1.2e6 0 1.2e10];
  car.c = [700 2100; 700 2100; 900 2700; 900 2700];
end

function yd = rhs(t, y, car, branch)
  x = y(1:7); v = y(8:14);
  U = car.B * x; V = car.B * v; U2 = U .* U;
  reb = bitand(branch, [1 2 4 8]') > 0;
  c = car.c(:, 1) .* ~reb + car.c(:, 2) .* reb;
  F = U .* (car.k(:, 1) + U2 .* (car.k(:, 2) + U2 .* (car.k(:, 3) + U2 .* car.k(:, 4)))) + c .* V;
  f = -(car.B' * F);
  f(4:7) -= car.ct * x(4:7);
  yd = [v; f .* car.minv];
end

function [value, isterminal, direction] = events(t, y, car, branch)
  value = car.B * y(8:14);
  isterminal = ones(4, 1);
  reb = bitand(branch, [1 2 4 8]') > 0;
  direction = 1 - 2 * reb;  % rebound: falling counts; compression: rising
end

function b = start_branch(y0, car)
  V = car.B * y0(8:14);
  a = rhs(0, y0, car, 0);
  r = car.B * a(8:14);
  b = 0;
  for i = 1:4
    if V(i) > 0 || (V(i) == 0 && r(i) >= 0)
      b = bitor(b, 2^(i - 1));
    end
  end
end

function [grid, ev, restarts] = simulate(y0, car, rtol, T)
  tg = linspace(0, T, 1001)';
  grid = zeros(1001, 14); grid(1, :) = y0';
  ev = zeros(0, 3); restarts = 0;
  t0 = 0; y = y0; branch = start_branch(y0, car); k = 2;
  while t0 < T
    opts = odeset('RelTol', rtol, 'AbsTol', 1e-3 * rtol, ...
                  'Events', @(t, yy) events(t, yy, car, branch));
    ts = [t0; tg(tg > t0)];
    if numel(ts) < 3, ts = [t0; (t0 + T) / 2; T]; end
    [tt, yy, te, ye, ie] = ode45(@(t, yy) rhs(t, yy, car, branch), ts, y, opts);
    t_seg = tt(end);
    if ~isempty(te), t_seg = te(1); end  % ode45 may return output times past the event
    seg = tg(tg > t0 & tg <= t_seg);
    [found, loc] = ismember(seg, tt);
    n = nnz(found);
    grid(k:k + n - 1, :) = yy(loc(found), :);
    k += n;
    if isempty(te), break; end
    te = te(1); ye = ye(1, :)';
    V = car.B * ye(8:14);
    for i = 1:4
      if any(ie == i) || abs(V(i)) <= 1e-12
        up = bitand(branch, 2^(i - 1)) == 0;
        branch = bitxor(branch, 2^(i - 1));
        ev(end + 1, :) = [te, i - 1, 2 * up - 1];
      end
    end
    t0 = te; y = ye; restarts += 1;
  end
  grid = grid(1:k - 1, :);
end

warning('off', 'all');  % ode45 warns at every terminal event
args = argv();
cname = args{1}; rtols = str2double(strsplit(args{2}, ',')); repeats = str2double(args{3});
out = args{4};
car = make_car();
y0 = zeros(14, 1);
if strcmp(cname, 'fc-pwl-roll'), y0(3) = 6 * pi / 180; else, y0(1) = 0.1; end
names = {'z','alpha','beta','x1','x2','x3','x4','z_dot','alpha_dot','beta_dot','x1_dot','x2_dot','x3_dot','x4_dot'};
for rtol = rtols
  status = 'ok';
  try
    [grid, ev, restarts] = simulate(y0, car, rtol, 5);  % warm-up
    walls = []; cpus = [];
    while numel(walls) < repeats
      w0 = tic; c0 = cputime;
      [grid, ev, restarts] = simulate(y0, car, rtol, 5);
      cpus(end + 1) = cputime - c0; walls(end + 1) = toc(w0);
    end
  catch err
    fprintf(stderr, 'octave_peer: rtol %g: %s\n', rtol, err.message);
    status = 'fail'; walls = NaN; cpus = NaN; grid = zeros(0, 14); ev = zeros(0, 3);
    restarts = -1;
  end
  name = 'octave-ode45';
  tag = sprintf('%.0e', rtol);
  f = fopen(sprintf('%s/%s.%s.%s.grid.csv', out, cname, name, tag), 'w');
  fprintf(f, 't%s\n', sprintf(',%s', names{:}));
  for i = 1:rows(grid)
    fprintf(f, '%.17g%s\n', (i - 1) * 5 / 1000, sprintf(',%.17g', grid(i, :)));
  end
  fclose(f);
  f = fopen(sprintf('%s/%s.%s.%s.events.csv', out, cname, name, tag), 'w');
  fprintf(f, 't,guard,dir,name\n');
  for i = 1:rows(ev)
    fprintf(f, '%.17g,%d,%d,suspension%d\n', ev(i, 1), ev(i, 2), ev(i, 3), ev(i, 2) + 1);
  end
  fclose(f);
  printf('%s,%s,reinit,%.3g,%.3g,0,%s,%d,%.6g,%.6g,%.6g,-1,-1,0,-1,-1,,,%d,,,,,,,,0,14,4,5,%.6g\n', ...
         cname, name, rtol, 1e-3 * rtol, status, numel(walls), median(walls), min(walls), ...
         max(walls), restarts, median(cpus));
end
