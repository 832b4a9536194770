import re,sys,subprocess
# Heuristic: a function body opens where a line ends with '{' and the text
# since the previous ';', '{' or '}' contains a ')' (a signature) and is not a
# control statement or a class/namespace/struct head or an initializer.
ctrl=re.compile(r'^\s*(if|for|while|switch|else|do|try|catch|namespace|struct|class|enum|union)\b')
def scan(path):
    src=open(path).read().split('\n')
    out=[]
    depth=0; stack=[]; head=''
    for ln,line in enumerate(src,1):
        code=re.sub(r'//.*','',line)
        code=re.sub(r'"(\\.|[^"\\])*"','""',code)
        for i,ch in enumerate(code):
            if ch=='{':
                h=head.strip()
                isfn = ')' in h and not ctrl.match(h.split('\n')[-1] if h else '') and not re.search(r'(=|return|\[&?\]|\[=\]|\[this\])\s*[^)]*$',h[:h.find('(')] if '(' in h else h) 
                # lambda: contains '](' or '] {'
                lam = bool(re.search(r'\]\s*(\(|\{|mutable)',h)) or bool(re.search(r'\]\s*\([^)]*\)\s*(->[^{]*)?$',h))
                stack.append((ln, isfn and not lam and not ctrl.match(h), h[-80:]))
                head=''
            elif ch=='}':
                if stack:
                    s,fn,h=stack.pop()
                    if fn: out.append((ln-s+1,s,h))
                head=''
            elif ch==';':
                head=''
            else:
                head+=ch
        head+='\n'
    return out
files=subprocess.run(['git','ls-files','*.hpp','*.cpp'],capture_output=True,text=True).stdout.split()
limit=int(sys.argv[1]) if len(sys.argv)>1 else 80
res=[]
for f in files:
    for n,s,h in scan(f):
        if n>limit: res.append((n,f,s,' '.join(h.split())[-70:]))
for r in sorted(res,reverse=True): print(*r)
