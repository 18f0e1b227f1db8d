#include "report/page_assets.h"

namespace relight::report {

const char* const kPageStyle = R"(<style>
body{font-family:sans-serif;margin:1.5em;max-width:1200px;color:#222}
h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;font-size:.85em;text-align:left}
td.n{text-align:right}tr.failed td,tr.skipped td{background:#fdd}
.status{font-weight:bold;padding:.3em .6em;display:inline-block}.status.ok{background:#dfd}.status.bad{background:#fbb}
.missing{border:2px dashed #c33;background:#fee;padding:.6em;margin:.4em 0;max-width:720px}
.overlay{position:relative;display:inline-block;line-height:0}.overlay svg.dirs{position:absolute;left:0;top:0;width:100%;height:100%}
img.map{image-rendering:pixelated}figure{margin:.6em 0}figcaption{font-size:.8em;color:#555}
.legend span{display:inline-block;margin-right:.8em;font-size:.8em}.legend i{display:inline-block;width:.9em;height:.9em;margin-right:.3em;vertical-align:middle}
.thumbs{display:flex;flex-wrap:wrap;gap:6px}.thumbs img{max-width:256px}
video{max-width:100%}.note{color:#666;font-size:.85em}
.heat{position:relative}.heat img{position:absolute;cursor:crosshair}.heat svg.axes{position:absolute;left:0;top:0;pointer-events:none}
.colourbar{font-size:.8em}.colourbar i{display:inline-block;width:240px;height:.9em;vertical-align:middle}
.rotpick{margin:.4em 0}.rotpick input{width:420px;vertical-align:middle}.rotpick output{font-weight:bold}
</style>
)";

// The weights viewer: shows any rotation's weights (bar chart, weight map, heat-strip marker)
// from the data of a .wviewer element (16-bit log codes, see weight_code in encode.h).
// The static page shows the first rotation; without scripts it stays so.
const char* const kWeightsViewerScript = R"(<script>
(function(){
  function bytes(b64){var s=atob(b64||''),a=new Uint8Array(s.length);for(var i=0;i<s.length;i++)a[i]=s.charCodeAt(i);return a;}
  function srgb(x){x=Math.max(0,Math.min(1,x));return x<=0.0031308?12.92*x:1.055*Math.pow(x,1/2.4)-0.055;}
  function css(r,g,b){return 'rgb('+Math.round(255*srgb(r))+','+Math.round(255*srgb(g))+','+Math.round(255*srgb(b))+')';}
  function fmt(v){if(v===0)return '0';var a=Math.abs(v);return (a<1e-3||a>=1e6)?v.toExponential(3):String(+v.toPrecision(4));}
  var want=/rotation=(\d+)/.exec(location.hash||'');
  var views=document.querySelectorAll('.wviewer');
  for(var q=0;q<views.length;q++)(function(v){
    var K=+v.dataset.k,N=+v.dataset.n,scale=+v.dataset.scale,lmax=+v.dataset.lmax,sec=v.dataset.sec;
    var raw=bytes(v.dataset.weights),W=new Float64Array(K*N*3);
    for(var j=0;j<K*N*3;j++){var c=raw[2*j]|(raw[2*j+1]<<8);
      if(c){var m=c&32767,x=scale*Math.pow(10,(m-1)/32766*8-8);W[j]=(c&32768)?-x:x;}}
    var angles=v.dataset.angles?v.dataset.angles.split(',').map(Number):[];
    var names=(v.dataset.names||'').split('|');
    var chart=document.getElementById(sec+'-weights');
    var bars=chart?chart.querySelectorAll('rect.bar'):[];
    var top=chart?+chart.dataset.top:0,base=chart?+chart.dataset.base:0,vmax=chart?+chart.dataset.vmax:1;
    var range=document.querySelector('#'+sec+'-rotation input.rot');
    var labelsOut=document.querySelectorAll('#'+sec+' .rot-label');
    var heat=document.querySelector('#'+sec+'-weights-heat .heat');
    var sel=heat?heat.querySelector('rect.sel'):null;
    var mapImg=document.querySelector('#'+sec+'-weightmap img');
    var LW=+v.dataset.lw||0,LH=+v.dataset.lh||0,lab=null;
    if(LW&&LH){var lb=bytes(v.dataset.labels);lab=new Uint16Array(LW*LH);for(var p=0;p<LW*LH;p++)lab[p]=lb[2*p]|(lb[2*p+1]<<8);}
    function name(k){return 'rotation '+(k+1)+' of '+K+(angles.length===K?' ('+fmt(angles[k])+'\u00b0)':'');}
    function show(k){
      k=Math.max(0,Math.min(K-1,k|0));
      for(var i=0;i<bars.length&&i<N;i++){
        var r=W[(k*N+i)*3],g=W[(k*N+i)*3+1],b=W[(k*N+i)*3+2],l=0.2126*r+0.7152*g+0.0722*b;
        var h=(base-top)*Math.max(0,Math.min(l,vmax))/vmax,mx=Math.max(r,g,b,1e-30);
        bars[i].setAttribute('y',(base-h).toFixed(2));bars[i].setAttribute('height',h.toFixed(2));
        bars[i].setAttribute('fill',css(0.3*r/mx,0.3*g/mx,0.3*b/mx));bars[i].setAttribute('data-value',l);
        var t=bars[i].querySelector('title');if(t)t.textContent=(names[i]||i)+': '+fmt(l);
      }
      if(chart)chart.setAttribute('data-rotation',k);
      for(var o=0;o<labelsOut.length;o++)labelsOut[o].textContent=name(k);
      if(range)range.value=k;
      if(sel&&heat){var dw=+heat.dataset.w;sel.setAttribute('x',(+heat.dataset.left+k*dw/K).toFixed(2));}
      if(mapImg&&lab){
        var cv=document.createElement('canvas');cv.width=LW;cv.height=LH;
        var cx=cv.getContext('2d'),im=cx.createImageData(LW,LH);
        for(var p=0;p<LW*LH;p++){var L=lab[p],o4=4*p;im.data[o4+3]=255;if(L>=N)continue;
          for(var ch=0;ch<3;ch++)im.data[o4+ch]=Math.round(255*srgb(Math.max(0,W[(k*N+L)*3+ch]/lmax)));}
        cx.putImageData(im,0,0);mapImg.src=cv.toDataURL('image/png');mapImg.setAttribute('data-rotation',k);
      }
      v.setAttribute('data-shown',k);
    }
    if(range)range.addEventListener('input',function(){show(+range.value);});
    if(heat){var hi=heat.querySelector('img');hi.addEventListener('click',function(e){
      var rc=hi.getBoundingClientRect();show(Math.floor((e.clientX-rc.left)/rc.width*K));});
      hi.addEventListener('mousemove',function(e){var rc=hi.getBoundingClientRect();
        var k=Math.floor((e.clientX-rc.left)/rc.width*K),i=Math.floor((e.clientY-rc.top)/rc.height*N);
        if(k>=0&&k<K&&i>=0&&i<N){var j=(k*N+i)*3;hi.title=(names[i]||i)+', '+name(k)+': '+fmt(0.2126*W[j]+0.7152*W[j+1]+0.0722*W[j+2]);}});}
    show(want?+want[1]:0);
  })(views[q]);
})();
</script>
)";

// Marks every image and video as loaded or not, for people and for the headless-browser test.
const char* const kLoadCheckScript = R"(<script>
(function(){
  function mark(){
    var imgs=document.getElementsByTagName('img'),ok=0,bad=[];
    for(var i=0;i<imgs.length;i++){var im=imgs[i],good=im.complete&&im.naturalWidth>0;
      im.setAttribute('data-loaded',good?'yes':'no');if(good)ok++;else bad.push(im.getAttribute('data-name'));}
    var vids=document.getElementsByTagName('video'),vok=0;
    for(var k=0;k<vids.length;k++){if(vids[k].readyState>=1){vids[k].setAttribute('data-loaded','yes');vok++;}}
    var s=document.getElementById('load-status');
    s.setAttribute('data-images',imgs.length);s.setAttribute('data-images-loaded',ok);
    s.setAttribute('data-videos',vids.length);s.setAttribute('data-videos-loaded',vok);
    s.textContent=ok+' of '+imgs.length+' images loaded'+(bad.length?' (not loaded: '+bad.join(', ')+')':'')+
      (vids.length?'; '+vok+' of '+vids.length+' videos ready':'');
  }
  var vids=document.getElementsByTagName('video');
  for(var k=0;k<vids.length;k++){vids[k].addEventListener('loadedmetadata',mark);vids[k].addEventListener('error',function(e){e.target.setAttribute('data-loaded','error');mark();});}
  window.addEventListener('load',mark);
})();
</script>
)";

}  // namespace relight::report
