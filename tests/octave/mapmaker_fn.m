% mapmaker.m from the CRAZY write-up (appendix A.3), the loop and the file
% output as printed, made a function: the map and the mazeval table come
% from files instead of being pasted into the script (the printed arena is too
% damaged to rebuild). Run:
%   octave-cli --eval "mapmaker_fn('../../maps/arena1.txt', '../../maps/arena1.sym', 'a.map', 'a.key')"
function mapmaker_fn(mapfile, symfile, mapname, keyname)
fid = fopen(mapfile); map = {}; while true; l = fgetl(fid); if ~ischar(l); break; endif; map{end+1} = l; endwhile; fclose(fid);
% The table in the seed's form: symbol, value, x-texture, y-texture.
fid = fopen(symfile); mazeval = {};
while true
  l = fgetl(fid); if ~ischar(l); break; endif
  l = strtrim(regexprep(l, '\s+#.*$', ''));
  if isempty(l) || l(1) == '#'; continue; endif
  l = strrep(l, ',', ' ');
  if l(1) == "'"; sym = l(2); rest = l(4:end); else; sym = l(1); rest = l(2:end); endif
  v = sscanf(rest, '%d');
  mazeval(end+1, :) = {sym, v(1), v(2), v(3)};
endwhile
fclose(fid);
mapc000 = zeros(64,64);
xmaptex = zeros(128);
ymaptex = zeros(128);
for y=0:63
  mapy = 64-y;
  for x=0:63
    mapx = x+1;
    sym = map{mapy}(mapx);
    sval = 0;
    for k=1:length(mazeval)
      if sym == mazeval{k,1}
        sval = mazeval{k,2};
        mapc000(y+1,x+1) = sval;
        xmaptex(sval+1) = mazeval{k,3};
        ymaptex(sval+1) = mazeval{k,4};
      endif
    endfor
  endfor
endfor
fid = fopen(mapname, "w");
fwrite(fid,0);
fwrite(fid, 192);
for y=1:64
  for x=1:64
    fwrite(fid, mapc000(y, x));
  endfor
endfor
fclose(fid);
fid = fopen(keyname,"w");
fwrite(fid,0);
fwrite(fid,80);
for x=1:128
  fwrite(fid,xmaptex(x));
endfor
for x=1:128
 fwrite(fid,ymaptex(x));
endfor
fclose(fid);
endfunction
