% dither_test.m from the CRAZY write-up (appendix A.2), reconstructed as
% ../shared/notes/seed-scripts.md reads the damaged text, and turned into a
% function so one run can make every golden file. Only the file name, dtype,
% colormap and output name are parameters; the algorithm is the script's.
%
% Run: octave-cli --eval "dither_test_fn('in.png', 1, 'out.bitmap')"
function dither_test_fn(fname, dtype, bitname, colors)
if nargin < 4
colors = [
       0 0 0 %50 50 50
       192 49 29 % red
       0 0 150 % blue
       187 187 187 % lt gray
       ];
endif
data = imread(fname);
if length(size(data)) == 2 % Grayscale image
  dither(:,:,1) = data;
  dither(:,:,2) = data;
  dither(:,:,3) = data;
else
  dither = data;
endif
texture = zeros(size(data(:,:,1)));
if dtype==1
  dmat = [ 0 1 7/16
           1 -1 3/16
           0 -1 5/16
           1 1 1/16 ];
elseif dtype==2
  dmat = [ 0 1 1/2
           1 -1 1/4
           0 -1 1/4 ];
elseif dtype==3
  dmat = [ 0 1 8/42
           0 2 4/42
           1 -2 2/42
           1 -1 4/42
           1 0 8/42
           1 1 4/42
           1 2 2/42
           2 -2 1/42
           2 -1 2/42
           2 0 4/42
           2 1 2/42
           2 2 1/42 ];
elseif dtype==4
  dmat = [0 0 0];
endif
rowmax = 160;
colmax = 80;
for row=1:rowmax
  for col=1:colmax
    r = double(dither(row,col,1));
    g = double(dither(row,col,2));
    b = double(dither(row,col,3));
    mindist = 1e6;
    mincol = 0;
    for k=1:4
      d0 = (r-colors(k,1))^2 + (g-colors(k,2))^2 + (b-colors(k,3))^2;
      if d0 < mindist
        mincol=k;
        mindist = d0;
      endif
    endfor
    err_rgb = [
      r - colors(mincol,1)
      g - colors(mincol,2)
      b - colors(mincol,3)
      ];
    dither(row,col,:) = colors(mincol,:)';
    texture(row,col) = mincol-1;
    for k=1:length(dmat(:,1))
      drow = row+dmat(k,1);
      dcol = col+dmat(k,2);
      c = dmat(k,3);
      if (drow <= rowmax) && (dcol <= colmax) && (dcol > 0)
        dither(drow,dcol,:) = squeeze(dither(drow,dcol,:)) + c*err_rgb;
      endif
    endfor
  endfor
endfor
bitmap = zeros(8*40*20);
for row=1:rowmax
  for col=1:colmax
    x = col-1;
    y = row-1;
    idx = 1 + bitand(y, 248)*40 + bitand(y, 7) + bitand(2*x, 504);
    bitp = texture(row,col) * (4^(3-bitand(x,3)));
    bitmap(idx) = bitor(bitmap(idx),bitp);
  endfor
endfor
fid = fopen(bitname,"w");
fwrite(fid,0);
fwrite(fid,128);
for k=1:length(bitmap)
  fwrite(fid,bitmap(k));
endfor
fclose(fid);
endfunction
