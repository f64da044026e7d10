#!/usr/bin/python3
"""Functions over 80 lines, for issue 28's target (no function over 80 lines in engine/, server/,
api/, db/ unless a note names it). A rough lexer, not a parser: comments and string literals are
blanked, and a '{' opens a function body when it follows ')' (maybe with const, noexcept,
override, '-> T' or a constructor's initialisers) outside any other function. Length is from the
signature's first line to the closing brace; lambdas count in their enclosing function.

usage: scripts/function_lengths.py [REPO] [FOLDER...]   (default: . engine server api db)
"""
import os
import re
import sys

def strip_code(s):
    out=[];i=0;n=len(s)
    while i<n:
        c=s[i]
        if s.startswith('//',i):
            j=s.find('\n',i); i=n if j<0 else j
        elif s.startswith('/*',i):
            j=s.find('*/',i+2); out.append('\n'*s[i:j].count('\n')); i=n if j<0 else j+2
        elif s.startswith('R"',i) and (i==0 or not (s[i-1].isalnum() or s[i-1]=='_')):
            j=s.find('(',i); d=s[i+2:j]; k=s.find(')'+d+'"',j); out.append('""'+'\n'*s[i:k].count('\n')); i=k+len(d)+2
        elif c=='"' or (c=="'" and not (i>0 and s[i-1].isalnum())):
            q=c; j=i+1
            while j<n and s[j]!=q: j+= 2 if s[j]=='\\' else 1
            out.append(q+q); i=j+1
        else: out.append(c); i+=1
    return ''.join(out)
root = sys.argv[1] if len(sys.argv) > 1 else '.'
folders = sys.argv[2:] or ['engine', 'server', 'api', 'db']
res=[]
for d in folders:
  for dp,_,fs in os.walk(os.path.join(root,d)):
    if '/data' in dp or 'node_modules' in dp: continue
    for f in fs:
      if not f.endswith(('.cpp','.hpp')): continue
      p=os.path.join(dp,f); s=strip_code(open(p,errors='replace').read())
      stack=[]  # each: ('fn', start_line) or ('other',)
      line=1; last=''  # text since the last ; { }
      for i,ch in enumerate(s):
        if ch=='\n': line+=1
        if ch=='{':
          infn=any(k[0]=='fn' for k in stack)
          t=last.strip()
          isfn=False
          if not infn:
            t2=re.sub(r'\s+',' ',t)
            if re.search(r'\)\s*(const|noexcept|override|final|mutable|\s)*(->\s*[\w:<>,\s\*&]+)?$',t2) or re.search(r'\)\s*:\s*[\w:]+\s*[\({].*$',t2) and not re.match(r'^(if|for|while|switch)\b',t2):
              if not re.match(r'.*\b(if|for|while|switch|catch)\s*\(',t2.split('(')[0]+'(') and not t2.startswith(('=','return')) and '=' not in t2.split('(')[0]:
                isfn=True
          if isfn:
            # start line: first line of the signature
            start=line - last.count('\n') + (len(last)-len(last.lstrip()) and last[:len(last)-len(last.lstrip())].count('\n'))
            m=re.search(r'([~\w:]+)\s*\(',t); stack.append(('fn',start,m.group(1) if m else '?'))
          else: stack.append(('other',))
          last=''
        elif ch=='}':
          if stack:
            k=stack.pop()
            if k[0]=='fn':
              n=line-k[1]+1
              if n>80: res.append((n,os.path.relpath(p,root),k[1],k[2]))
          last=''
        elif ch==';':
          last=''
        else: last+=ch
for r in sorted(res,reverse=True): print(*r)
print(len(res),'functions over 80 lines')
